#include "stages/io/frame_sink.h"

#include <cmath>
#include <cstdio>

namespace vtp {

void FrameChecksum::AddBytes(const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash_ ^= bytes[i];
    hash_ *= 0x100000001b3ULL;
  }
}

void FrameChecksum::Add(const Message<TactileFrame>& m) {
  AddBytes(&m.seq, sizeof m.seq);
  AddBytes(&m.stamp_ns, sizeof m.stamp_ns);
  AddBytes(&m.origin_ns, sizeof m.origin_ns);
  AddBytes(&m.payload.rows, sizeof m.payload.rows);
  AddBytes(&m.payload.cols, sizeof m.payload.cols);
  AddBytes(m.payload.values.data(), sizeof(float) * static_cast<std::size_t>(m.payload.size()));
}

void FrameSink::Process() {
  while (frames.Read(message_)) {
    const TactileFrame& f = message_.payload;
    if (f.rows < 1 || f.cols < 1 || f.size() > kMaxTaxels) {
      CountBadInput();
      continue;
    }
    checksum_.Add(message_);
    ++received_;
    if (p_.print_every > 0 && received_ % static_cast<std::uint64_t>(p_.print_every) == 0) {
      double sum = 0;
      float peak = 0;
      for (int i = 0; i < f.size(); ++i) {
        sum += f.values[static_cast<std::size_t>(i)];
        peak = std::fmax(peak, f.values[static_cast<std::size_t>(i)]);
      }
      std::printf("%s: frame %llu  %dx%d  sum %.0f  peak %.0f\n", name().c_str(),
                  static_cast<unsigned long long>(message_.seq), f.rows, f.cols, sum, peak);
    }
    return;  // one message per Process: the executor batches
  }
}

}  // namespace vtp
