#pragma once
/// @file
/// MarkerPoseSink: the end of a marker chain. Counts poses (valid, tracked), optionally
/// prints one line every N poses, and keeps a checksum of everything received, which is
/// how tests compare two runs.
///
/// Ports: in `poses` (MarkerPose, queue).
///
///   sink:
///     kind: MarkerPoseSink
///     params: {print_every: 30}

#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/vision/vision_types.h"

namespace vtp {

struct MarkerPoseSinkParams {
  std::int64_t print_every = 0;

  template <class V>
  void Visit(V& v) {
    v("print_every", print_every, "print a pose every N received; 0: silent").NonNegative();
  }
};

class MarkerPoseSink final : public StageOf<MarkerPoseSink> {
 public:
  using Params = MarkerPoseSinkParams;
  static constexpr std::string_view kKind = "MarkerPoseSink";
  static constexpr std::string_view kDoc =
      "consumes marker poses; counts valid and tracked ones, prints every N, keeps a checksum";

  explicit MarkerPoseSink(const Params& p) : p_(p) {}
  void Process() override;

  std::uint64_t received() const { return received_; }
  std::uint64_t valid() const { return valid_; }
  std::uint64_t tracked() const { return tracked_; }
  std::uint64_t checksum() const { return hash_; }
  const MarkerPose& last() const { return last_.payload; }

  InputPort<MarkerPose> poses{*this, "poses"};

 private:
  void Add(const void* data, std::size_t n);

  Params p_;
  Message<MarkerPose> last_;
  std::uint64_t received_ = 0;
  std::uint64_t valid_ = 0;
  std::uint64_t tracked_ = 0;
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace vtp
