#pragma once
/// @file
/// SsdPatchTracker: XVision-style SSD tracking of one image patch by inverse-compositional
/// Gauss–Newton (Baker & Matthews 2004), coarse to fine.
///
/// Per frame (Track):
///  1. Prediction: the last warp, moved by the last frame's centre motion when
///     `predict_motion` (constant velocity).
///  2. A Gaussian pyramid (cv::pyrDown) of the predicted box plus `margin_px` only.
///  3. From the coarsest level down: sample the image through the warp (bilinear, into
///     buffers sized at Init), residual e = I(W(x; p)) − T(x) (with `normalize`, I is first
///     brought to T's mean and standard deviation over the patch: zero mean and gain),
///     Δp = H⁻¹ Σ SDᵀ e with the steepest-descent images SD and Hessian H precomputed per
///     level (ssd_template.h), W ← W ∘ W(Δp)⁻¹; a level ends when the largest motion of a
///     template corner under W(Δp) falls below `epsilon_px` (that level's pixels) or after
///     `max_iterations`.
///  4. If the patch is lost (more than `max_outside_fraction` of it outside the region, or a
///     degenerate warp) or its RMS residual exceeds `reacquire_residual`: re-acquisition by
///     an exhaustive SSD search (cv::matchTemplate, TM_SQDIFF; TM_CCOEFF_NORMED, the SSD of
///     zero-mean unit-gain patches, when normalizing) over ±`search_radius_px` around the
///     predicted position, in the image rectified by the predicted warp, then step 3 again.
///     The better of the two attempts is kept.
///  5. A result that is still lost or above `reacquire_residual` is not accepted: the
///     tracker keeps (and reports) its previous warp with converged = false.
///
/// No allocation per frame once warm (buffers grow only when a region outgrows them),
/// except inside cv::matchTemplate on the re-acquisition path.

#include <array>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "stages/ssd/ssd_pyramid.h"
#include "stages/ssd/ssd_template.h"
#include "stages/vision/vision_types.h"

namespace vtp::ssd {

struct SsdOptions {
  WarpKind warp = WarpKind::kAffine;
  int pyramid_levels = 3;   ///< used down to a coarsest template side of 6 px
  int max_iterations = 30;  ///< per pyramid level
  double epsilon_px = 0.03;
  double reacquire_residual = 25;  ///< RMS grey levels (0..255)
  int search_radius_px = 32;       ///< 0: no re-acquisition
  int margin_px = 16;              ///< added around the predicted box for the pyramid
  bool normalize = false;
  bool predict_motion = true;
  double max_outside_fraction = 0.3;
};

/// The state of one patch after a frame.
struct SsdPatchResult {
  Eigen::Matrix3d H_tl = Eigen::Matrix3d::Identity();  ///< template (top-left origin) → image
  std::array<double, 8> parameters{};                  ///< ssd_warp.h's published form
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double residual = 0;  ///< RMS grey levels per pixel at the last iterate
  bool converged = false;
  bool reacquired = false;
  bool lost = false;  ///< no usable estimate this frame (the previous warp is reported)
  int iterations = 0;
};

class SsdPatchTracker {
 public:
  explicit SsdPatchTracker(const SsdOptions& options);

  /// Takes the template from `frame` (8-bit grey, BGR or BGRA) in `box`. Throws
  /// std::invalid_argument (what and why) for a box outside the frame, smaller than
  /// 8 × 8 px, or without enough texture for the warp.
  void Init(const cv::Mat& frame, const cv::Rect& box);
  /// Takes the template from a template image; call Locate before tracking.
  void InitFromTemplate(const cv::Mat& template_image);
  /// Finds the template in the whole of `frame` (exhaustive SSD) and sets the warp there.
  void Locate(const cv::Mat& frame);

  /// Sets the current warp (template top-left coordinates → image), e.g. a guess.
  void SetWarp(const Eigen::Matrix3d& H_tl);
  Eigen::Matrix3d warp() const;

  /// Tracks the patch into `frame` (same type as at Init).
  const SsdPatchResult& Track(const cv::Mat& frame);
  const SsdPatchResult& result() const { return result_; }

  int width() const { return width_; }
  int height() const { return height_; }
  int levels() const { return levels_; }
  const SsdOptions& options() const { return options_; }

 private:
  struct Attempt {
    Eigen::Matrix3d H_c = Eigen::Matrix3d::Identity();
    double residual = 0;
    bool converged = false;
    bool lost = true;
    int iterations = 0;
  };
  struct LevelOutcome {
    double residual = 0;
    bool converged = false;
    bool lost = false;
    int iterations = 0;
  };

  void BuildTemplate(const cv::Mat& grey_source, const cv::Rect& box);
  cv::Rect RegionFor(const Eigen::Matrix3d& H_c, const cv::Size& frame_size, int extra_px) const;
  Attempt RunPyramid(const cv::Mat& frame, const Eigen::Matrix3d& start);
  template <int kNp>
  LevelOutcome IterateLevel(int level, Eigen::Matrix3d& G);
  LevelOutcome IterateLevelDispatch(int level, Eigen::Matrix3d& G);
  bool Reacquire(const cv::Mat& frame, const Eigen::Matrix3d& start, Eigen::Matrix3d& found);
  void Publish(const Attempt& a, bool reacquired, bool accepted);

  SsdOptions options_;
  int width_ = 0;
  int height_ = 0;
  int levels_ = 0;
  bool initialized_ = false;
  Eigen::Vector2d center_offset_ = Eigen::Vector2d::Zero();  // c
  std::array<SsdTemplateLevel, RoiPyramid::kMaxLevels> template_;
  cv::Mat template_u8_;  // level-0 template for the exhaustive search
  RoiPyramid pyramid_;
  std::vector<float> warped_;
  Eigen::Matrix3d H_c_ = Eigen::Matrix3d::Identity();
  Eigen::Vector2d velocity_px_ = Eigen::Vector2d::Zero();
  cv::Mat search_grey_;
  cv::Mat search_window_;
  cv::Mat match_scores_;
  SsdPatchResult result_;
};

}  // namespace vtp::ssd
