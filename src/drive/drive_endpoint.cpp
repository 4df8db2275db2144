#include "baleka/drive/drive_endpoint.hpp"

#include <cmath>

namespace baleka {

using namespace amc;

DriveEndpoint::DriveEndpoint(Drive* drive, const EndpointParams& p, std::uint64_t seed)
    : drive_(drive), p_(p), rng_(seed) {}

void DriveEndpoint::on_frame(const WireFrame& f, const SerialChannel& ch) {
  if (f.dropped) return;
  // Feed byte by byte, so each decoded request knows when its first and last bytes arrived.
  std::size_t in_frame_start = 0;
  for (std::size_t k = 0; k < f.n; ++k) {
    const std::size_t before = dec_.pending();
    if (before == 0) in_frame_start = k;
    const auto crc_before = dec_.counters().header_crc_errors + dec_.counters().data_crc_errors;
    dec_.feed(&f.bytes[k], 1, [&](const Frame& req) {
      const std::size_t len = kHeaderBytes + (req.ndata ? req.ndata + 2u : 0u);
      const std::size_t first = k + 1 >= len ? k + 1 - len : in_frame_start;
      handle(req, ch.byte_end_ns(f.t_start_ns, first), ch.byte_end_ns(f.t_start_ns, k));
    });
    const auto crc_after = dec_.counters().header_crc_errors + dec_.counters().data_crc_errors;
    if (crc_after != crc_before && p_.reply_on_frame_error && !pending_) {
      // Optional: answer a frame with a bad CRC with status 0x08, header only.
      const std::int64_t t = ch.byte_end_ns(f.t_start_ns, k);
      if (ch.byte_end_ns(f.t_start_ns, in_frame_start) >= busy_until_ns_) {
        pending_ = true;
        pending_req_ = Frame{};
        pending_status_ = kFrameError;
        reply_at_ns_ = t + std::llround(p_.latency_us * 1e3);
        busy_until_ns_ = reply_at_ns_;
        ++c_.frame_errors_answered;
      }
    }
  }
}

void DriveEndpoint::handle(const Frame& req, std::int64_t t_first_ns, std::int64_t t_end_ns) {
  if (req.address != p_.address && req.address != 0x00) return;
  ++c_.requests;
  if (pending_ || t_first_ns < busy_until_ns_) {
    ++c_.dropped_requests;
    return;
  }
  std::uint8_t status = kComplete;
  const bool write = (req.cmd & kCmdWrite) != 0;
  if (write) {
    const bool is_access = req.index == kWriteAccess.index && req.offset == kWriteAccess.offset;
    if (!is_access && !write_access_) {
      status = kNoWriteAccess;
      ++c_.write_refused;
    } else if (is_access) {
      write_access_ = req.data_i32() != 0;
    } else if (req.index == kControlWord.index && req.offset == kControlWord.offset) {
      const std::uint32_t v = static_cast<std::uint32_t>(req.data_i32());
      if (v & kCtlResetEvents) drive_->reset_events();
      if (v & kCtlZeroPosition) drive_->zero_position();
      drive_->set_bridge((v & kCtlBridgeInhibit) == 0);
    } else if (req.index == kCurrentCommand.index && req.offset == kCurrentCommand.offset) {
      drive_->set_command(command_to_current(req.data_i32(), p_.scale));
      ++c_.current_commands;
      if (last_pos_sample_ns_ >= 0) last_latency_ns_ = t_end_ns - last_pos_sample_ns_;
    } else if (req.index == kPositionCommand.index || req.index == kGainSet.index ||
               req.index == kConfigSet.index || req.index == 0x38) {
      // Accepted and ignored in current mode.
    } else {
      status = kInvalidCommand;
    }
  }
  std::int64_t lat = std::llround(p_.latency_us * 1e3);
  if (p_.latency_jitter_us > 0) {
    std::uniform_real_distribution<double> u(0.0, p_.latency_jitter_us * 1e3);
    lat += std::llround(u(rng_));
  }
  pending_ = true;
  pending_req_ = req;
  pending_status_ = status;
  reply_at_ns_ = t_end_ns + lat;
  busy_until_ns_ = reply_at_ns_;  // updated to the reply's end when it is sent
}

std::uint16_t DriveEndpoint::status_word(Reg r) const {
  if (r.offset == kBridgeStatus.offset) return drive_->bridge_enabled() ? 0x0001 : 0x0000;
  if (r.offset == kDriveProtection.offset) return drive_->fault() ? 0x0008 : 0x0000;
  if (r.offset == kSystemStatus1.offset)
    return static_cast<std::uint16_t>((drive_->limiting() ? 0x0020 : 0) |
                                      (drive_->foldback_active() ? 0x0040 : 0) |
                                      (!drive_->bridge_enabled() ? 0x0002 : 0));
  return 0;
}

void DriveEndpoint::send_reply(SerialChannel* out) {
  if (!pending_) return;
  pending_ = false;
  const Frame& req = pending_req_;
  std::uint8_t data[2 * kMaxWords] = {};
  std::uint8_t words = 0;
  std::uint8_t status = pending_status_;
  if (status == kComplete && (req.cmd & kCmdRead)) {
    std::int32_t v = 0;
    bool known = true;
    if (req.index == kMeasuredCurrent.index && req.offset == kMeasuredCurrent.offset) {
      v = current_to_dc1(drive_->read_current(), p_.scale);
    } else if (req.index == kCurrentDemand.index && req.offset == kCurrentDemand.offset) {
      v = current_to_dc1(drive_->command(), p_.scale);
    } else if (req.index == kMeasuredPosition.index && req.offset == kMeasuredPosition.offset) {
      v = drive_->read_position_counts();
      last_pos_sample_ns_ = reply_at_ns_;
    } else if (req.index == kMeasuredVelocity.index && req.offset == kMeasuredVelocity.offset) {
      v = counts_per_s_to_ds1(drive_->velocity_counts_per_s(), p_.scale);
    } else if (req.index == kBridgeStatus.index) {
      v = status_word(Reg{req.index, req.offset});
    } else if (req.index == kWriteAccess.index) {
      v = write_access_ ? 0x000F : 0;
    } else {
      known = false;
    }
    if (!known) {
      status = kInvalidCommand;
    } else {
      words = req.words > 2 ? 2 : req.words;
      const std::uint32_t u = static_cast<std::uint32_t>(v);
      for (int i = 0; i < 2 * words; ++i) data[i] = static_cast<std::uint8_t>(u >> (8 * i));
    }
  }
  const Bytes b = encode_reply(req.seq, status, 0, words, data);
  const std::int64_t t0 = out->send(reply_at_ns_, b.data(), b.size());
  busy_until_ns_ = out->byte_end_ns(t0, b.size() - 1);
  ++c_.replies;
}

}  // namespace baleka
