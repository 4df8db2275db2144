// BusSystem: the two RS-485 drive links, the drives' protocol endpoints and the STM32
// firmware, advanced in time order on one clock (integer ns). It knows bytes and times, not
// physics: the drives it talks to are ticked by whoever owns them (the Runner).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "baleka/drive.hpp"
#include "baleka/drive_endpoint.hpp"
#include "baleka/firmware.hpp"
#include "baleka/serial_link.hpp"

namespace baleka {

class BusSystem {
 public:
  BusSystem(const LinkParams& link, const EndpointParams& ep, const FirmwareParams& fw,
            std::array<Drive*, 2> drives, Controller* controller, std::uint64_t seed, bool capture);
  // Deliver frames, send replies and run the firmware for everything due at or before t.
  void process_until(std::int64_t t_ns);

  const Firmware& firmware() const { return fw_; }
  Firmware& firmware() { return fw_; }
  const DriveEndpoint& endpoint(int m) const { return *eps_[static_cast<std::size_t>(m)]; }
  const SerialChannel& tx(int m) const { return *tx_[static_cast<std::size_t>(m)]; }
  const std::vector<CaptureRecord>& capture() const { return capture_; }
  void set_fault_rates(double bit_error_rate, double frame_drop_rate);

 private:
  std::array<std::unique_ptr<SerialChannel>, 2> tx_, rx_;
  std::array<std::unique_ptr<DriveEndpoint>, 2> eps_;
  Firmware fw_;
  std::vector<CaptureRecord> capture_;
};

}  // namespace baleka
