// CRC-16 checksums of the robot's serial links (thesis table 7.1).
// XMODEM (poly 0x1021, init 0x0000, no reflection, xorout 0; check 0x31C3) on the
// drive links; CCITT-FALSE (poly 0x1021, init 0xFFFF; check 0x29B1) on the PC link.
#pragma once

#include <cstddef>
#include <cstdint>

namespace baleka {

// Continue a CRC-16 (poly 0x1021, MSB first) over `n` bytes from state `crc`.
std::uint16_t crc16_1021(std::uint16_t crc, const std::uint8_t* data, std::size_t n);

inline std::uint16_t crc16_xmodem(const std::uint8_t* data, std::size_t n) {
  return crc16_1021(0x0000, data, n);
}
inline std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n) {
  return crc16_1021(0xFFFF, data, n);
}

}  // namespace baleka
