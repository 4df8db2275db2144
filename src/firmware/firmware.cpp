#include "baleka/firmware/firmware.hpp"

#include <algorithm>
#include <cstring>

#include "baleka/bus/crc.hpp"

namespace baleka {

using namespace amc;

namespace {
// Sequence bits of the final firmware (thesis table C.1).
constexpr std::uint8_t kSeqKill = 0b0001;
constexpr std::uint8_t kSeqWriteEnable = 0b0010;
constexpr std::uint8_t kSeqBridgeEnable = 0b0100;
constexpr std::uint8_t kSeqCurrent = 0b0011;
constexpr std::uint8_t kSeqReadCurrent = 0b1100;
constexpr std::uint8_t kSeqReadPosition = 0b1111;
constexpr std::uint8_t kSeqReadVelocity = 0b0101;
constexpr std::uint8_t kSeqZero = 0b0000;
constexpr std::uint8_t kSeqPosition = 0b1010;
constexpr std::uint8_t kSeqConfig = 0b1001;
constexpr Reg kGainWord[3] = {{0x38, 0x00}, {0x38, 0x02}, {0x38, 0x04}};
constexpr std::uint8_t kAllFresh = 0x3F;
}  // namespace

Firmware::Firmware(const FirmwareParams& p, Controller* controller)
    : p_(p), ctl_(controller), pc_rx_(p.pc_receiver) {
  reset();
}

void Firmware::reset() {
  cycle_start_ = 0;
  next_cycle_ = 0;
  nplan_ = iplan_ = 0;
  setup_stage_ = 0;
  rx_len_ = {0, 0};
  flush_ns_ = 0;
  cycle_last_end_ns_ = 0;
  fb_ = {};
  fresh_ = 0;
  last_ran_ = killed_ = kill_requested_ = false;
  out_ = {};
  ncontrol_ = 0;
  last_parse_ns_ = -1;
  pc_rx_.reset();
  start_ = trigger_ = false;
  ncmdq_ = nsending_ = {0, 0};
  icmd_pending_ = pcmd_pending_ = false;
  tele_ = {};
  c_ = {};
  if (ctl_) ctl_->reset();
}

std::int64_t Firmware::next_event_ns() const {
  std::int64_t t = next_cycle_;
  if (iplan_ < nplan_) t = std::min(t, plan_[iplan_].t);
  return t;
}

void Firmware::plan_cycle(std::int64_t t0) {
  nplan_ = iplan_ = 0;
  std::int64_t t = t0;
  if (p_.pc_link) {
    // What the PC queued: the set-up frames, then the current command or else the position
    // command, each followed by Td. (Both drives keep one timing: the longer queue's.)
    for (int m = 0; m < 2; ++m) {
      sending_[m] = cmdq_[m];
      nsending_[m] = ncmdq_[m];
      ncmdq_[m] = 0;
      if (icmd_pending_ || pcmd_pending_) {
        sending_[m][nsending_[m]++] =
            icmd_pending_
                ? encode_write_i32(kSeqCurrent, kCurrentCommand, icmd_[m], p_.frame_pad_bytes)
                : encode_write_i32(kSeqPosition, kPositionCommand, pcmd_[m], p_.frame_pad_bytes);
      }
    }
    if (icmd_pending_)
      icmd_pending_ = false;
    else
      pcmd_pending_ = false;
    const std::size_t n = std::max(nsending_[0], nsending_[1]);
    for (std::size_t k = 0; k < n; ++k) {
      plan_[nplan_++] = {t, Act::send_queued, static_cast<std::uint8_t>(k)};
      t += p_.setup_spacing_ns;
    }
  } else {
    const int nsetup = p_.zero_position_at_start ? 3 : 2;
    for (int k = setup_stage_; k < nsetup; ++k) {
      plan_[nplan_++] = {t, Act::send_setup, static_cast<std::uint8_t>(k)};
      t += p_.setup_spacing_ns;
    }
    setup_stage_ = nsetup;
  }
  for (int k = 0; k < 3; ++k)
    plan_[nplan_++] = {t + k * p_.read_spacing_ns, Act::send_read, static_cast<std::uint8_t>(k)};
  plan_[nplan_++] = {t + 2 * p_.read_spacing_ns + p_.parse_delay_ns, Act::parse, 0};
}

void Firmware::send(int m, std::int64_t t, const Bytes& b, std::array<SerialChannel*, 2> tx) {
  const std::int64_t start = tx[m]->send(t, b.data(), b.size());
  const std::int64_t end = tx[m]->byte_end_ns(start, b.size() - 1);
  if (start > t) cycle_late_ = true;
  cycle_last_end_ns_ = std::max(cycle_last_end_ns_, end);
}

void Firmware::end_cycle_checks() {
  if (c_.cycles == 0) return;
  // Late frames, traffic past the period's end, or a plan the period cut short.
  if (cycle_late_ || cycle_last_end_ns_ > next_cycle_ || iplan_ < nplan_) ++c_.overruns;
  if (iplan_ < nplan_ && plan_[nplan_ - 1].act == Act::parse) ++c_.skipped_cycles;
}

void Firmware::process(std::int64_t t, std::array<SerialChannel*, 2> tx,
                       const std::array<const SerialChannel*, 2>& rx) {
  if (t >= next_cycle_) {
    end_cycle_checks();
    cycle_start_ = next_cycle_;
    next_cycle_ += p_.period_ns;
    cycle_late_ = false;
    cycle_last_end_ns_ = cycle_start_;
    rx_len_ = {0, 0};
    flush_ns_ = t;
    if (p_.pc_link && c_.cycles > 0) send_telemetry(cycle_start_);
    fresh_ = 0;
    ++c_.cycles;
    plan_cycle(cycle_start_);
  }
  while (iplan_ < nplan_ && plan_[iplan_].t <= t) {
    const Action a = plan_[iplan_++];
    const std::size_t pad = p_.frame_pad_bytes;
    switch (a.act) {
      case Act::send_setup: {
        Bytes b;
        if (a.which == 0) b = encode_write_u16(kSeqWriteEnable, kWriteAccess, 0x000F, pad);
        if (a.which == 1) b = encode_write_u16(kSeqBridgeEnable, kControlWord, 0x0000, pad);
        if (a.which == 2) b = encode_write_i32(kSeqZero, kControlWord, kCtlZeroPosition, pad);
        for (int m = 0; m < 2; ++m) send(m, a.t, b, tx);
        break;
      }
      case Act::send_queued:
        for (int m = 0; m < 2; ++m)
          if (a.which < nsending_[m]) send(m, a.t, sending_[m][a.which], tx);
        break;
      case Act::send_read: {
        Bytes b;
        if (a.which == 0) b = encode_read(kSeqReadCurrent, kMeasuredCurrent, 1, pad);
        if (a.which == 1) b = encode_read(kSeqReadPosition, kMeasuredPosition, 2, pad);
        if (a.which == 2) b = encode_read(kSeqReadVelocity, kMeasuredVelocity, 2, pad);
        for (int m = 0; m < 2; ++m) send(m, a.t, b, tx);
        break;
      }
      case Act::parse: {
        last_parse_ns_ = a.t;
        for (int m = 0; m < 2; ++m) {
          // The DMA buffer as it stands now: complete frames plus the bytes of the frame
          // still arriving that have landed by now.
          std::array<std::uint8_t, 64> snap = rx_[m];
          std::size_t n = rx_len_[m];
          if (const WireFrame* h = rx[m]->head(); h && !h->dropped) {
            for (std::size_t k = 0; k < h->n && n < p_.rx_buffer_bytes; ++k) {
              const std::int64_t tb = rx[m]->byte_end_ns(h->t_start_ns, k);
              if (tb > a.t) break;
              if (tb > flush_ns_) snap[n++] = h->bytes[k];
            }
          }
          fresh_ |= static_cast<std::uint8_t>(parse_buffer(snap.data(), n, m, &fb_, &c_.crc_errors)
                                              << (3 * m));
          // The telemetry's motor data: refreshed only when all three replies came in.
          if (((fresh_ >> (3 * m)) & 7) == 7)
            tele_.motor[m] = {fb_.current_dc1[m], fb_.counts[m], fb_.velocity_ds1[m]};
        }
        if (killed_) break;
        const std::int64_t tw = a.t + p_.write_delay_ns;
        if (kill_requested_) {
          kill(tw, tx);
          last_ran_ = false;
          break;
        }
        if (fresh_ != kAllFresh) {
          ++c_.skipped_cycles;
          for (int k = 0; k < 6; ++k)
            if (!(fresh_ & (1u << k))) ++c_.missing_replies;
          last_ran_ = false;
          break;
        }
        if (p_.pc_link && !start_) {
          ++c_.idle_cycles;
          last_ran_ = false;
          break;
        }
        if (p_.pc_link && pc_rx_.data_valid() && ctl_->load_gains(pc_rx_.consume().gains))
          ++c_.gain_loads;
        ControlInput in;
        in.fb = fb_;
        in.dt_s = static_cast<double>(p_.period_ns) * 1e-9;
        in.cycle = ncontrol_++;
        in.trigger = trigger_;
        if (deferred_) {
          // The controller's step is someone else's: wait here for its answer.
          pending_ = true;
          pending_in_ = in;
          pending_tw_ = tw;
          pending_tx_ = tx;
          return;
        }
        ctl_->step(in, &out_);
        finish_control(tw, tx);
        break;
      }
    }
  }
}

// KILL_BRIDGE to both drives at tw; nothing is written after it.
void Firmware::kill(std::int64_t tw, std::array<SerialChannel*, 2> tx) {
  const Bytes b = encode_write_u16(kSeqKill, kControlWord, kCtlBridgeInhibit, p_.frame_pad_bytes);
  for (int m = 0; m < 2; ++m) send(m, tw, b, tx);
  killed_ = true;
  ++c_.bridge_kills;
}

// After the controller's step (out_): its log, and its current commands on the wire at tw.
void Firmware::finish_control(std::int64_t tw, std::array<SerialChannel*, 2> tx) {
  ++c_.controller_runs;
  last_ran_ = true;
  if (out_.clear_trigger) trigger_ = false;
  if (p_.pc_link) {
    const ControlDiagnostics& d = out_.diag;
    const double log[8] = {
        out_.current_a[0], out_.current_a[1], d.f_r, d.f_s, d.r, d.s, d.e_r, d.e_s};
    for (std::size_t k = 0; k < 8; ++k) tele_.log[k] = static_cast<float>(log[k]);
    icmd_pending_ = false;  // the controller's command replaces the PC's
  }
  if (out_.kill_bridge) {
    kill(tw, tx);
    return;
  }
  for (int m = 0; m < 2; ++m) {
    const Bytes b =
        encode_write_i32(kSeqCurrent, kCurrentCommand,
                         current_to_command(out_.current_a[m], p_.scale), p_.frame_pad_bytes);
    send(m, tw, b, tx);
  }
}

void Firmware::answer(const ControlOutput& out) {
  if (!pending_) return;
  pending_ = false;
  out_ = out;
  finish_control(pending_tw_, pending_tx_);
}

void Firmware::on_rx_frame(int m, const WireFrame& f, const SerialChannel& ch) {
  if (f.dropped) return;
  for (std::size_t k = 0; k < f.n; ++k) {
    if (rx_len_[m] >= p_.rx_buffer_bytes) return;                // DMA in normal mode: buffer full
    if (ch.byte_end_ns(f.t_start_ns, k) <= flush_ns_) continue;  // before the DMA was armed
    rx_[m][rx_len_[m]++] = f.bytes[k];
  }
}

void Firmware::send_telemetry(std::int64_t t) {
  if (!pc_tx_) return;
  tele_.status = fresh_;  // the replies' validity since the last packet
  const pclink::TelemetryBytes b = pclink::encode(tele_);
  pc_tx_->send(t, b.data(), b.size());
  ++c_.telemetry_frames;
}

void Firmware::enqueue(int m, const Bytes& b) {
  if (ncmdq_[m] >= kQueueDepth) {
    ++c_.queue_drops;  // xQueueSend's 1 ms timeout runs out: the frame is dropped
    return;
  }
  cmdq_[m][ncmdq_[m]++] = b;
}

void Firmware::handle_command(const pclink::Command& c) {
  // The common rules: every valid packet stops control (RX_DATA_VALID is the receiver's).
  start_ = false;
  trigger_ = false;
  const std::size_t pad = p_.frame_pad_bytes;
  auto both = [&](const Bytes& b) {
    for (int m = 0; m < 2; ++m) enqueue(m, b);
  };
  switch (c.op) {
    case pclink::kKillBridge:
      both(encode_write_u16(kSeqKill, kControlWord, kCtlBridgeInhibit, pad));
      break;
    case pclink::kWriteEnable:
      both(encode_write_u16(kSeqWriteEnable, kWriteAccess, 0x000F, pad));
      break;
    case pclink::kBridgeEnable:
      both(encode_write_u16(kSeqBridgeEnable, kControlWord, 0x0000, pad));
      break;
    case pclink::kZeroPosition:
      both(encode_write_i32(kSeqZero, kControlWord, kCtlZeroPosition, pad));
      break;
    case pclink::kGainSet:
      both(encode_write_i32(kSeqZero, amc::kGainSet, (c.status & pclink::kStatusGainSet) ? 8 : 0,
                            pad));
      break;
    case pclink::kGainChangeM1:
    case pclink::kGainChangeM2: {
      // Both read M1C, M1P and M2C (the firmware's bug: op 13 does not read the M2 fields).
      const int m = c.op == pclink::kGainChangeM1 ? 0 : 1;
      const std::int32_t w[3] = {c.m1c, c.m1p, c.m2c};
      for (int k = 0; k < 3; ++k) enqueue(m, encode_write_i32(kSeqZero, kGainWord[k], w[k], pad));
      break;
    }
    case pclink::kConfigSet:
      both(encode_write_u16(kSeqConfig, amc::kConfigSet, (c.status & pclink::kStatusConfig) ? 1 : 0,
                            pad));
      break;
    case pclink::kCurrentCommand:
      icmd_ = {c.m1c, c.m2c};
      icmd_pending_ = true;
      break;
    case pclink::kPositionCommand:
      pcmd_ = {c.m1p, c.m2p};
      pcmd_pending_ = true;
      break;
    case pclink::kStartControl:
      start_ = (c.status & pclink::kStatusStart) != 0;
      break;
    case pclink::kTriggerOneshot:
      trigger_ = c.trigger != 0;
      start_ = true;
      break;
    default:
      ++c_.unknown_ops;
      break;
  }
}

void Firmware::on_pc_frame(const WireFrame& f, const SerialChannel& ch) {
  if (f.dropped) return;
  for (std::size_t k = 0; k < f.n; ++k)
    if (pc_rx_.feed(f.bytes[k], ch.byte_end_ns(f.t_start_ns, k)) ==
        pclink::PcReceiver::Result::valid)
      handle_command(pc_rx_.packet());
}

std::uint8_t Firmware::parse_buffer(const std::uint8_t* buf, std::size_t n, int motor,
                                    DriveFeedback* fb, std::uint64_t* crc_errors) {
  std::uint8_t bits = 0;
  int matches = 0;
  std::size_t parsed_end = 0;
  for (std::size_t i = 0; i + 1 < n && matches < 5; ++i) {
    if (buf[i] != kSof || buf[i + 1] != kMasterAddress) continue;
    ++matches;
    if (i + 2 >= n) break;
    const std::uint8_t type = (buf[i + 2] >> 2) & 0x0F;
    std::size_t len;
    int k;
    if (type == kSeqReadCurrent) {
      len = 2;
      k = 0;
    } else if (type == kSeqReadPosition) {
      len = 4;
      k = 1;
    } else if (type == kSeqReadVelocity) {
      len = 4;
      k = 2;
    } else {
      continue;  // the ack to the current write and anything else are ignored
    }
    if (i + 8 + len + 2 > n) continue;  // not all there: the value stays stale
    const std::uint8_t* d = buf + i + 8;
    const std::uint16_t crc = crc16_xmodem(d, len);
    if (d[len] != (crc >> 8) || d[len + 1] != (crc & 0xFF)) {
      // A start pattern inside the data of a reply already parsed is no frame of its own:
      // it still uses up one of the five matches, as on the robot, but is not a CRC error.
      if (crc_errors && i >= parsed_end) ++*crc_errors;
      continue;
    }
    parsed_end = i + 8 + len + 2;
    if (k == 0) {
      fb->current_dc1[motor] = static_cast<std::int16_t>(d[0] | (d[1] << 8));
    } else {
      const std::uint32_t u =
          static_cast<std::uint32_t>(d[0]) | (static_cast<std::uint32_t>(d[1]) << 8) |
          (static_cast<std::uint32_t>(d[2]) << 16) | (static_cast<std::uint32_t>(d[3]) << 24);
      if (k == 1)
        fb->counts[motor] = static_cast<std::int32_t>(u);
      else
        fb->velocity_ds1[motor] = static_cast<std::int32_t>(u);
    }
    bits |= static_cast<std::uint8_t>(1u << k);
  }
  return bits;
}

}  // namespace baleka
