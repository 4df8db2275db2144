#include "baleka/serve/pc_client.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "port.hpp"

namespace baleka {

PcClient::PcClient(const std::string& where) {
  if (where.rfind("tcp:", 0) == 0) {
    const std::string rest = where.substr(4);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) throw std::runtime_error(where + ": expected tcp:HOST:PORT");
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const std::string host = rest.substr(0, colon), port = rest.substr(colon + 1);
    if (getaddrinfo(host.c_str(), port.c_str(), &hints, &res) != 0 || !res)
      throw std::runtime_error(where + ": cannot resolve " + host);
    fd_ = socket(res->ai_family, res->ai_socktype, res->ai_protocol);
    const bool ok = fd_ >= 0 && connect(fd_, res->ai_addr, res->ai_addrlen) == 0;
    freeaddrinfo(res);
    if (!ok) {
      const auto e = sys_error(where);
      if (fd_ >= 0) close(fd_);
      throw e;
    }
    int one = 1;
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    return;
  }
  fd_ = open(where.c_str(), O_RDWR | O_NOCTTY);
  if (fd_ < 0) throw sys_error(where);
  termios tio{};
  if (tcgetattr(fd_, &tio) == 0) {
    // Raw 8N1 at the link's 500000 baud (a pseudo-terminal ignores the speed).
    cfmakeraw(&tio);
    cfsetispeed(&tio, B500000);
    cfsetospeed(&tio, B500000);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    tcsetattr(fd_, TCSANOW, &tio);
    // What waited in the port before it was opened is stale, and a queue that filled while
    // nobody read lost whole packets no reader can count: reading starts with the live bytes.
    tcflush(fd_, TCIFLUSH);
  }
}

PcClient::~PcClient() {
  if (fd_ >= 0) close(fd_);
}

void PcClient::send_raw(const std::uint8_t* b, std::size_t n) {
  while (n > 0) {
    const ssize_t k = write(fd_, b, n);
    if (k < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw sys_error("PC link write");
    }
    b += k;
    n -= static_cast<std::size_t>(k);
  }
}

void PcClient::send(const pclink::Command& c) {
  const pclink::CommandBytes b = pclink::encode(c);
  send_raw(b.data(), b.size());
}

bool PcClient::read(pclink::Telemetry* t, double timeout_s) {
  using Clock = std::chrono::steady_clock;
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    bool got = false;
    while (in_pos_ < in_len_ && !got)
      parser_.feed(&in_[in_pos_++], 1, [&](const pclink::Telemetry& p) {
        *t = p;
        got = true;
      });
    if (got) return true;
    const double left = std::chrono::duration<double>(end - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left * 1e3) + 1);
    if (r < 0 && errno != EINTR) throw sys_error("PC link poll");
    if (r <= 0) continue;
    const ssize_t k = ::read(fd_, in_, sizeof(in_));
    // The other end is gone (a closed terminal reads EIO, a closed socket 0 bytes).
    if ((k < 0 && errno == EIO) || (k == 0 && (p.revents & (POLLHUP | POLLERR | POLLIN)))) {
      closed_ = true;
      return false;
    }
    if (k < 0 && errno != EINTR && errno != EAGAIN) throw sys_error("PC link read");
    in_pos_ = 0;
    in_len_ = k > 0 ? static_cast<std::size_t>(k) : 0;
  }
}

bool PcClient::read(pclink::TelemetrySI* t, double timeout_s) {
  pclink::Telemetry raw;
  if (!read(&raw, timeout_s)) return false;
  *t = pclink::to_si(raw);
  return true;
}

pclink::Command PcClient::command(std::uint8_t op, const GainSet& g) {
  pclink::Command c;
  c.op = op;
  c.gains = g;
  return c;
}

}  // namespace baleka
