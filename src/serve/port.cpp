#include "port.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/sockios.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/inotify.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace baleka {

namespace {

void poll_in(int fd, int timeout_us) {
  pollfd p{fd, POLLIN, 0};
  const timespec ts{timeout_us / 1000000, (timeout_us % 1000000) * 1000L};
  ppoll(&p, 1, &ts, nullptr);
}

class PtyPort : public PcPort {
 public:
  PtyPort() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master_ < 0) throw sys_error("posix_openpt");
    if (grantpt(master_) != 0 || unlockpt(master_) != 0) throw sys_error("grantpt/unlockpt");
    const char* name = ptsname(master_);
    if (!name) throw sys_error("ptsname");
    path_ = name;
    // The server holds the terminal open itself: a client may come and go, and the bytes
    // waiting for it can be counted.
    slave_ = open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (slave_ < 0) throw sys_error(path_);
    termios tio{};
    if (tcgetattr(slave_, &tio) != 0) throw sys_error("tcgetattr " + path_);
    cfmakeraw(&tio);  // bytes as they are: no echo, no line editing, no CR/LF mapping
    cfsetispeed(&tio, B500000);
    cfsetospeed(&tio, B500000);
    if (tcsetattr(slave_, TCSANOW, &tio) != 0) throw sys_error("tcsetattr " + path_);
    // Each read of the terminal by a client is an access event: how lock-step knows it read.
    // Its opens and closes say whether a client holds it (the server's own open came first).
    notify_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (notify_ < 0 || inotify_add_watch(notify_, name, IN_ACCESS | IN_OPEN | IN_CLOSE) < 0)
      throw sys_error("inotify " + path_);
  }
  ~PtyPort() override {
    close(notify_);
    if (slave_ >= 0) close(slave_);
    if (master_ >= 0) close(master_);
  }
  std::string where() const override { return path_; }
  std::size_t read_some(std::uint8_t* buf, std::size_t n) override {
    const ssize_t k = read(master_, buf, n);
    return k > 0 ? static_cast<std::size_t>(k) : 0;
  }
  bool write_all(const std::uint8_t* b, std::size_t n) override {
    take_reads();
    read_since_write_ = false;
    written_at_ = std::chrono::steady_clock::now();
    std::size_t done = 0;
    while (done < n) {
      const ssize_t k = write(master_, b + done, n - done);
      if (k <= 0) {
        if (k < 0 && errno == EINTR) continue;
        return false;  // the terminal's buffer is full: nobody is reading
      }
      done += static_cast<std::size_t>(k);
    }
    return true;
  }
  bool drained() override {
    // Bytes written to the master reach the terminal's input queue a moment later (the
    // kernel's flip buffer): an empty queue alone does not say they were read, a client's
    // read since the write and an empty queue does. An empty queue long after the write
    // does too: the client flushed it (pyserial does on open) rather than read it.
    if (take_reads()) read_since_write_ = true;
    int n = 0;
    if (ioctl(slave_, FIONREAD, &n) != 0 || n != 0) return false;
    return read_since_write_ ||
           std::chrono::steady_clock::now() - written_at_ > std::chrono::milliseconds(50);
  }
  bool has_reader() override {
    if (take_reads()) read_since_write_ = true;
    return ever_read_ && clients_ > 0;
  }
  void wait(int timeout_us) override {
    pollfd p[2] = {{master_, POLLIN, 0}, {notify_, POLLIN, 0}};
    const timespec ts{timeout_us / 1000000, (timeout_us % 1000000) * 1000L};
    ppoll(p, 2, &ts, nullptr);
  }
  void wait_input(int timeout_us) override { poll_in(master_, timeout_us); }

 private:
  // Whether a client read the terminal since the last call; counts its opens and closes.
  bool take_reads() {
    bool any = false;
    alignas(inotify_event) char buf[4096];
    for (ssize_t k; (k = read(notify_, buf, sizeof(buf))) > 0;)
      for (ssize_t at = 0; at + static_cast<ssize_t>(sizeof(inotify_event)) <= k;) {
        inotify_event e;
        std::memcpy(&e, buf + at, sizeof e);
        if (e.mask & IN_ACCESS) any = true;
        if (e.mask & IN_OPEN) ++clients_;
        if ((e.mask & IN_CLOSE) && clients_ > 0) --clients_;
        if (e.mask & IN_Q_OVERFLOW) clients_ = std::max(clients_, 1);  // a close may be lost
        at += static_cast<ssize_t>(sizeof(inotify_event) + e.len);
      }
    ever_read_ = ever_read_ || any;
    return any;
  }
  int master_ = -1, slave_ = -1, notify_ = -1;
  std::string path_;
  bool read_since_write_ = true;
  bool ever_read_ = false;
  int clients_ = 0;  // clients holding the terminal open
  std::chrono::steady_clock::time_point written_at_{};
};

class TcpPort : public PcPort {
 public:
  explicit TcpPort(int port) {
    listen_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    if (listen_ < 0) throw sys_error("socket");
    int one = 1;
    setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0)
      throw sys_error("127.0.0.1:" + std::to_string(port));
    if (listen(listen_, 1) != 0) throw sys_error("listen");
    socklen_t len = sizeof(a);
    getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~TcpPort() override {
    if (client_ >= 0) close(client_);
    close(listen_);
  }
  std::string where() const override { return "tcp:127.0.0.1:" + std::to_string(port_); }
  std::size_t read_some(std::uint8_t* buf, std::size_t n) override {
    if (!accept_client()) return 0;
    const ssize_t k = recv(client_, buf, n, 0);
    if (k == 0 || (k < 0 && errno != EAGAIN && errno != EINTR)) drop_client();
    return k > 0 ? static_cast<std::size_t>(k) : 0;
  }
  bool write_all(const std::uint8_t* b, std::size_t n) override {
    if (!accept_client()) return false;
    std::size_t done = 0;
    while (done < n) {
      const ssize_t k = send(client_, b + done, n - done, MSG_NOSIGNAL);
      if (k <= 0) {
        if (k < 0 && errno == EINTR) continue;
        if (k < 0 && errno != EAGAIN) drop_client();
        return false;
      }
      done += static_cast<std::size_t>(k);
    }
    return true;
  }
  bool drained() override {
    if (!accept_client()) return false;
    int n = 0;
    return ioctl(client_, SIOCOUTQ, &n) == 0 && n == 0;
  }
  bool has_reader() override { return accept_client(); }
  void wait(int timeout_us) override { poll_in(client_ >= 0 ? client_ : listen_, timeout_us); }
  void wait_input(int timeout_us) override { wait(timeout_us); }

 private:
  bool accept_client() {
    if (client_ >= 0) return true;
    client_ = accept4(listen_, nullptr, nullptr, SOCK_NONBLOCK);
    if (client_ < 0) return false;
    int one = 1;
    setsockopt(client_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    return true;
  }
  void drop_client() {
    close(client_);
    client_ = -1;
  }
  int listen_ = -1, client_ = -1, port_ = 0;
};

}  // namespace

std::unique_ptr<PcPort> open_pty_port() {
  return std::make_unique<PtyPort>();
}
std::unique_ptr<PcPort> open_tcp_port(int port) {
  return std::make_unique<TcpPort>(port);
}

}  // namespace baleka
