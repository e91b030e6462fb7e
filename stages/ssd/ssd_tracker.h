#pragma once
/// @file
/// SsdTracker: XVision-style SSD tracking of several named patches in one camera's
/// frames (ssd_patch_tracker.h: inverse-compositional Gauss–Newton on a pyramid of each
/// patch's region, re-acquisition by local exhaustive SSD search).
///
/// The templates come from the first frame received (`patches`: boxes in its pixels) and/or
/// from template image files (`template_files`, located in the first frame by an
/// exhaustive SSD search over the whole image). Every later frame is tracked from the
/// previous estimate. A frame that is empty or whose size or channel count differs from
/// the first is counted as bad input and skipped. A box that does not fit the first frame,
/// or a patch without texture, stops the graph with a ConfigError naming the patch.
///
/// Ports: in `frames` (CameraFrame); out `patches` (TrackedPatches: per patch the warp
/// parameters (ssd_warp.h's published form), centre, RMS residual, converged,
/// reacquired, iterations; on the first frame the templates' own positions).
///
///   left_ssd:
///     kind: SsdTracker
///     params: {patches: "tip_l:290,200,32,32; tip_r:350,200,32,32", warp: affine,
///              pyramid_levels: 3, reacquire_residual: 25, search_radius_px: 32}

#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_pyramid.h"
#include "stages/ssd/ssd_warp.h"
#include "stages/vision/camera_frame.h"
#include "stages/vision/vision_types.h"

namespace vtp {

struct SsdTrackerParams {
  std::string patches = "patch:304,224,32,32";  ///< the centre of a 640 × 480 frame
  std::string template_files;
  std::string warp = "affine";
  int pyramid_levels = 3;
  int max_iterations = 30;
  double epsilon_px = 0.03;
  double reacquire_residual = 25;
  int search_radius_px = 32;
  int margin_px = 16;
  bool normalize = false;
  bool predict_motion = true;

  template <class V>
  void Visit(V& v) {
    v("patches", patches,
      "boxes in the first frame: [name:]x,y,w,h separated by ';' (empty: template_files only)");
    v("template_files", template_files,
      "template images, located in the first frame: [name:]path separated by ';'");
    v("warp", warp, "translation | similarity | affine | homography")
        .Satisfies("translation, similarity, affine or homography",
                   [](const std::string& w) { return ssd::ParseWarpKind(w).has_value(); });
    v("pyramid_levels", pyramid_levels, "coarse-to-fine levels of each patch's region (1..6)")
        .InRange(1, ssd::RoiPyramid::kMaxLevels);
    v("max_iterations", max_iterations, "Gauss-Newton iterations per level (1..500)")
        .InRange(1, 500);
    v("epsilon_px", epsilon_px, "converged when an update moves no template corner this far")
        .Above(0)
        .Below(10);
    v("reacquire_residual", reacquire_residual,
      "RMS grey-level residual above which the patch is searched for (and not accepted)")
        .Positive();
    v("search_radius_px", search_radius_px, "re-acquisition search half-width; 0: none")
        .InRange(0, 512);
    v("margin_px", margin_px, "added around the predicted box for the region's pyramid")
        .InRange(0, 512);
    v("normalize", normalize, "photometric normalization: zero mean and gain per patch");
    v("predict_motion", predict_motion, "start from a constant-velocity prediction");
  }
  /// patches and template_files: at least one patch, each list parses, at most
  /// TrackedPatches::kMaxPatches in all (the parsers' messages say what is wrong).
  void Check(ParamCheck& c) const;
  /// The tracker options these parameters give (after ValidateParams).
  ssd::SsdOptions Options() const;
};

/// Fills one TrackedPatches entry from a tracker's result.
void FillTrackedPatch(std::string_view name, WarpKind kind, const ssd::SsdPatchResult& r,
                      TrackedPatches::Patch& out);

class SsdTracker final : public StageOf<SsdTracker> {
 public:
  using Params = SsdTrackerParams;
  static constexpr std::string_view kKind = "SsdTracker";
  static constexpr std::string_view kDoc =
      "SSD tracking of named image patches (inverse-compositional Gauss-Newton, ROI "
      "pyramid, local re-acquisition): warp, centre, residual, converged per patch";

  explicit SsdTracker(const Params& p);
  /// Reads the template files. @throws ConfigError.
  void Start() override;
  void Process() override;

  InputPort<CameraFrame> frames{*this, "frames"};
  OutputPort<TrackedPatches> patches{*this, "patches"};

 private:
  void InitTrackers(const cv::Mat& image);

  Params params_;
  ssd::SsdOptions options_;
  std::vector<std::string> names_;
  std::vector<cv::Rect> boxes_;           // per patch from `patches`
  std::vector<cv::Mat> template_images_;  // per patch from `template_files`, after them
  std::vector<ssd::SsdPatchTracker> trackers_;
  bool initialized_ = false;
  cv::Size size_;
  int type_ = 0;
  Message<CameraFrame> message_;
  TrackedPatches out_;
};

}  // namespace vtp
