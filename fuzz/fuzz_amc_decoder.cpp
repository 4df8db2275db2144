// libFuzzer: the AMC stream decoder on arbitrary bytes, in both directions; every frame it
// yields must re-encode to itself (its CRCs held).
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "baleka/bus/amc_frame.hpp"

using namespace baleka::amc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (FrameKind k : {FrameKind::request, FrameKind::reply}) {
    StreamDecoder d(k);
    d.feed(data, size, [&](const Frame& f) {
      Bytes b = k == FrameKind::reply
                    ? encode_reply(f.seq, f.status1(), f.status2(), f.words, f.data.data())
                    : encode_request(f.address, f.seq, f.cmd, Reg{f.index, f.offset}, f.words,
                                     f.data.data());
      StreamDecoder again(k);
      int n = 0;
      again.feed(b.data(), b.size(), [&](const Frame& g) {
        if (g.words != f.words || g.seq != f.seq ||
            std::memcmp(g.data.data(), f.data.data(), f.ndata) != 0)
          std::abort();
        ++n;
      });
      if (n != 1) std::abort();
    });
  }
  return 0;
}
