#pragma once
/// @file
/// FrameSink: the end of a tactile chain that prints a summary every N frames, or just
/// consumes them. It keeps a checksum of every frame received, which is how tests
/// compare two runs bit for bit.
///
/// Ports: in `frames` (TactileFrame).
///
///   sink:
///     kind: FrameSink
///     params: {print_every: 0}

#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct FrameSinkParams {
  std::int64_t print_every = 0;

  template <class V>
  void Visit(V& v) {
    v("print_every", print_every, "print a one-line summary every N frames; 0: silent")
        .NonNegative();
  }
};

/// FNV-1a over the bytes of each frame's values, sequence number and stamps.
class FrameChecksum {
 public:
  void Add(const Message<TactileFrame>& m);
  std::uint64_t value() const { return hash_; }

 private:
  void AddBytes(const void* data, std::size_t n);
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

class FrameSink final : public StageOf<FrameSink> {
 public:
  using Params = FrameSinkParams;
  static constexpr std::string_view kKind = "FrameSink";
  static constexpr std::string_view kDoc =
      "consumes tactile frames; prints a summary every N frames and keeps a checksum";

  explicit FrameSink(const Params& p) : p_(p) {}
  void Process() override;

  std::uint64_t checksum() const { return checksum_.value(); }
  std::uint64_t received() const { return received_; }

  InputPort<TactileFrame> frames{*this, "frames"};

 private:
  Params p_;
  Message<TactileFrame> message_;
  FrameChecksum checksum_;
  std::uint64_t received_ = 0;
};

}  // namespace vtp
