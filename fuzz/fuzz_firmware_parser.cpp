// libFuzzer: the firmware's reply parser (A5 FF search, type by sequence bits, data CRC) on
// arbitrary buffers up to and past the 50-byte RX buffer; it must never read out of bounds.
#include <cstdint>
#include <vector>

#include "baleka/firmware/firmware.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> exact(data, data + size);  // no slack for ASan to hide an overrun
  baleka::DriveFeedback fb;
  std::uint64_t crc = 0;
  baleka::Firmware::parse_buffer(exact.data(), exact.size(), size % 2, &fb, &crc);
  return 0;
}
