#include "baleka/sil/firmware_image.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "baleka_sil_abi.h"

namespace baleka {

namespace fs = std::filesystem;

struct FirmwareImage::Impl {
  void* handle = nullptr;
  const baleka_sil_api* api = nullptr;
  baleka_sil_host host{};
};

namespace {

// A private copy of the library: dlopen of one path twice shares one image, and each
// simulated MCU needs its own RAM.
std::string private_copy(const std::string& library) {
  const fs::path dir = fs::temp_directory_path();
  std::string tmpl = (dir / "baleka-firmware-XXXXXX.so").string();
  const int fd = ::mkstemps(tmpl.data(), 3);
  if (fd < 0)
    throw FirmwareImageError("cannot make a private copy of " + library + " in " + dir.string());
  std::ifstream in(library, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w <= 0) break;
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  ::close(fd);
  if (left != 0) {
    ::unlink(tmpl.c_str());
    throw FirmwareImageError("cannot copy " + library + " to " + tmpl);
  }
  return tmpl;
}

}  // namespace

FirmwareImage::FirmwareImage(const std::string& library) : impl_(std::make_unique<Impl>()) {
  if (!fs::is_regular_file(library))
    throw FirmwareImageError(library +
                             ": no such firmware library (build one with `baleka sil build`)");
  const std::string copy = private_copy(library);
  impl_->handle = ::dlopen(copy.c_str(), RTLD_NOW | RTLD_LOCAL);
  ::unlink(copy.c_str());  // the mapping stays; nothing is left behind
  if (!impl_->handle) throw FirmwareImageError(library + ": cannot load: " + ::dlerror());
  auto entry = reinterpret_cast<baleka_sil_entry_fn>(::dlsym(impl_->handle, "baleka_sil_entry"));
  if (!entry) {
    ::dlclose(impl_->handle);
    throw FirmwareImageError(library +
                             ": not a firmware library built by `baleka sil build` "
                             "(no baleka_sil_entry)");
  }
  impl_->api = entry();
  if (!impl_->api || impl_->api->abi_version != BALEKA_SIL_ABI_VERSION ||
      impl_->api->api_size < sizeof(baleka_sil_api)) {
    const unsigned v = impl_->api ? impl_->api->abi_version : 0u;
    ::dlclose(impl_->handle);
    throw FirmwareImageError(library + ": built for SIL ABI version " + std::to_string(v) +
                             ", this baleka speaks version " +
                             std::to_string(BALEKA_SIL_ABI_VERSION) + ": rebuild it");
  }
  info_ = impl_->api->build_info ? impl_->api->build_info : "";
  impl_->host.user = this;
  impl_->host.tx = [](void* u, int uart, int64_t t, const uint8_t* b, size_t n, int64_t bn) {
    auto* self = static_cast<FirmwareImage*>(u);
    if (self->tx_) self->tx_(uart, t, b, n, bn);
  };
  impl_->host.gpio = [](void* u, int port, int pin, int level) {
    auto* self = static_cast<FirmwareImage*>(u);
    if (self->gpio_) self->gpio_(port, pin, level);
  };
  impl_->host.log = [](void* u, const char* text) {
    auto* self = static_cast<FirmwareImage*>(u);
    if (self->log_) self->log_(text);
  };
}

FirmwareImage::~FirmwareImage() {
  if (impl_ && impl_->handle) ::dlclose(impl_->handle);
}

bool FirmwareImage::boot() {
  return impl_->api->boot(&impl_->host) == 0;
}
std::int64_t FirmwareImage::next_event_ns() const {
  return impl_->api->next_event_ns();
}
bool FirmwareImage::run_until(std::int64_t t) {
  return impl_->api->run_until(t) == 0;
}
void FirmwareImage::rx(int uart, std::int64_t t, std::uint8_t b) {
  impl_->api->rx(uart, t, b);
}
void FirmwareImage::set_pin(int port, int pin, bool level) {
  impl_->api->set_pin(port, pin, level ? 1 : 0);
}

FirmwareImageStats FirmwareImage::stats() const {
  baleka_sil_stats s{};
  impl_->api->stats(&s);
  FirmwareImageStats o;
  o.systicks = s.systicks;
  o.isrs = s.isrs;
  o.context_switches = s.context_switches;
  o.spin_waits = s.spin_waits;
  o.idle_waits = s.idle_waits;
  o.rx_to_dma = s.rx_to_dma;
  o.rx_to_dr = s.rx_to_dr;
  o.rx_lost = s.rx_lost;
  o.overruns = s.overruns;
  o.error_irqs = s.error_irqs;
  o.tx_frames = s.tx_frames;
  o.busy_refusals = s.busy_refusals;
  o.memcpy_clips = s.memcpy_clips;
  return o;
}

std::string FirmwareImage::fault() const {
  const char* f = impl_->api->fault();
  return f ? f : "";
}

}  // namespace baleka
