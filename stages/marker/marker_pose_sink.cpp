#include "stages/marker/marker_pose_sink.h"

#include <cstdio>

#include "pipeline/config_error.h"

namespace vtp {

void MarkerPoseSink::Add(const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    hash_ ^= bytes[i];
    hash_ *= 0x100000001b3ULL;
  }
}

void MarkerPoseSink::Process() {
  if (!poses.Read(last_)) return;
  const MarkerPose& p = last_.payload;
  if (p.marker_count < 0 || p.marker_count > MarkerPose::kMaxMarkers) {
    CountBadInput();
    return;
  }
  ++received_;
  if (p.valid) ++valid_;
  if (p.valid && p.tracking) ++tracked_;
  const double fields[] = {p.X_CO.rotation.w(),      p.X_CO.rotation.x(),
                           p.X_CO.rotation.y(),      p.X_CO.rotation.z(),
                           p.X_CO.translation_m.x(), p.X_CO.translation_m.y(),
                           p.X_CO.translation_m.z(), p.reprojection_error_px};
  Add(&last_.seq, sizeof last_.seq);
  Add(&last_.origin_ns, sizeof last_.origin_ns);
  Add(&p.valid, sizeof p.valid);
  Add(&p.marker_count, sizeof p.marker_count);
  Add(fields, sizeof fields);
  if (p_.print_every <= 0 || received_ % static_cast<std::uint64_t>(p_.print_every) != 0) return;
  const Eigen::Vector3d t = p.X_CO.translation_m * 1e3;
  std::printf(
      "%s: pose %llu %s%s  t (%.2f, %.2f, %.2f) mm  q (%.4f, %.4f, %.4f, %.4f)  %d marker%s"
      "  reproj %.3f px\n",
      name().c_str(), static_cast<unsigned long long>(last_.seq), p.valid ? "valid" : "none",
      p.tracking ? " tracked" : "", t.x(), t.y(), t.z(), p.X_CO.rotation.w(), p.X_CO.rotation.x(),
      p.X_CO.rotation.y(), p.X_CO.rotation.z(), p.marker_count, p.marker_count == 1 ? "" : "s",
      p.reprojection_error_px);
}

}  // namespace vtp
