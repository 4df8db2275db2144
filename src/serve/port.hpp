// The server's end of the PC link: a pseudo-terminal's master or a TCP listener on 127.0.0.1
// with one client at a time. Non-blocking; bytes, not packets.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

namespace baleka {

// A failed system call as an exception: `what: strerror(errno)`.
inline std::runtime_error sys_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

class PcPort {
 public:
  virtual ~PcPort() = default;
  // The device path, or tcp:127.0.0.1:PORT: what pclink.Link and PcClient take.
  virtual std::string where() const = 0;
  // Bytes from the client now (0: none, or no client).
  virtual std::size_t read_some(std::uint8_t* buf, std::size_t n) = 0;
  // Bytes to the client; false if they could not all go (no client, or it is not reading).
  virtual bool write_all(const std::uint8_t* b, std::size_t n) = 0;
  // Everything written has been read by the client (lock-step's condition).
  virtual bool drained() = 0;
  // A client that reads is there: connected (TCP), or holding the terminal open and has read
  // it since the server opened it.
  virtual bool has_reader() = 0;
  // Waits up to timeout_us for bytes from the client (or a client), or for it to read.
  virtual void wait(int timeout_us) = 0;
  // Waits up to timeout_us for bytes from the client alone.
  virtual void wait_input(int timeout_us) = 0;
};

// Throws std::runtime_error with the reason.
std::unique_ptr<PcPort> open_pty_port();
std::unique_ptr<PcPort> open_tcp_port(int port);

}  // namespace baleka
