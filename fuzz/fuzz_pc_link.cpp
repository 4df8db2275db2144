// libFuzzer: the PC link's decoders on arbitrary byte streams: the firmware's receive windows
// (with byte gaps from the input), its opcode handling, and a PC's telemetry parser. Nothing
// may crash, and the receiver's counts must add up.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "baleka/control/flashed_controller.hpp"
#include "baleka/firmware/firmware.hpp"
#include "baleka/firmware/pc_link.hpp"

namespace pl = baleka::pclink;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Pairs (gap, byte): the gap's low two bits hold the byte back 0, 0.1, 1 or 5 ms.
  pl::PcReceiver rx;
  std::int64_t t = 900'000'000;  // starts inside the start-up delay
  std::vector<std::uint8_t> stream;
  std::uint64_t pending = 0;
  for (std::size_t i = 0; i + 1 < size; i += 2) {
    static const std::int64_t gaps[4] = {0, 100'000, 1'000'000, 5'000'000};
    t += 20'000 + gaps[data[i] & 3];
    stream.push_back(data[i + 1]);
    const auto r = rx.feed(data[i + 1], t);
    if (r == pl::PcReceiver::Result::valid) {
      const pl::Command& c = rx.packet();
      if (pl::encode(c).size() != pl::kCommandBytes) std::abort();
    }
  }
  const auto& c = rx.counters();
  if (c.windows != c.valid + c.no_start + c.crc_errors) std::abort();
  pending = c.bytes - c.bytes_lost - c.windows * pl::kCommandBytes;
  if (pending >= pl::kCommandBytes) std::abort();

  // The firmware's handling of whatever the stream holds, in frames of up to 69 bytes.
  baleka::FirmwareParams fp;
  fp.pc_link = true;
  fp.pc_receiver.start_delay_ns = 0;
  baleka::FlashedController ctl;
  baleka::Firmware fw(fp, &ctl);
  baleka::LinkParams lp;
  lp.baud = pl::kBaud;
  baleka::SerialChannel ch(lp, 1, 2, 1);
  for (std::size_t k = 0; k < stream.size(); k += pl::kCommandBytes) {
    const std::size_t n = std::min(pl::kCommandBytes, stream.size() - k);
    ch.send(static_cast<std::int64_t>(k) * 20'000, stream.data() + k, n);
    fw.on_pc_frame(ch.pop(), ch);
  }

  // A PC reading the same bytes as telemetry.
  pl::TelemetryParser tp;
  std::uint64_t got = 0;
  tp.feed(data, size, [&](const pl::Telemetry&) { ++got; });
  if (got != tp.counters().packets || got * pl::kTelemetryBytes > size) std::abort();
  // The packets lost are the bytes skipped between good packets, rounded to whole packets.
  const auto& tc = tp.counters();
  if (tc.packets_lost * pl::kTelemetryBytes >
      tc.bytes_skipped + tc.packets * (pl::kTelemetryBytes / 2))
    std::abort();
  if (size >= pl::kTelemetryBytes) {
    pl::Telemetry tel;
    (void)pl::decode_telemetry(data, &tel);
  }
  return 0;
}
