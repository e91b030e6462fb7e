#pragma once
/// @file
/// OpticalThreeAxis: three-axis force per sensing element of an optical tactile sensor,
/// from the camera image of its rubber elements (the optical paper; optical_three_axis.md).
///
/// Each element is a circular region of interest (ROI) around its nominal image centre.
/// The first `baseline_frames` images, taken with nothing touching, are averaged into a
/// per-element baseline, so Δg = g − g_baseline removes stray light and vignetting. Then,
/// per frame and element, over the contact area (pixels with Δg > grey_threshold):
///
///   P   = C_v ∫Δg dS                 linear force estimate, N (dS = pixel_size_m²)
///   F_z = material(P)                piecewise-linear material function, N
///   x_G = ∫Δg·x dS / ∫Δg dS          grey-value centroid, px
///   u   = (x_G − x_ref)·pixel_size   centroid displacement, m; x_ref is the centroid
///                                    when contact was made (or the nominal centre)
///   F_xy = shear_stiffness · u       shear force, N
///
/// Flags per element: TOUCH when F_z ≥ touch_force_n (F_L), OVER when F_z ≥ over_force_n
/// (F_H), SLIP when an element in contact moved its centroid by more than dr_m since the
/// previous frame, the discrete time derivative the paper compares with dr (with
/// slip_sample_period_s > 0 the threshold is the speed dr / slip_sample_period_s, so it no
/// longer depends on the frame rate). Array flags: SEARCH while no element is in contact
/// (F_z ≥ contact_force_n), MOVE while in contact below F_L (keep approaching), TOUCH,
/// SLIP and OVER when any element has them. The element with the largest force and the
/// direction to re-push along its normal are reported for the velocity generator, and
/// the object's stiffness class from the force increase ΔF within progress_time_s of
/// touching (soft when ΔF < soft_delta_n).
///
/// Ports: in `images` (GreyImage), out `forces` (OpticalForces). An image of the wrong
/// size is counted in bad_inputs and skipped. During the baseline frames an output with
/// baseline_ready = false and the SEARCH flag is emitted, so frames and forces pair up.
///
///   three_axis:
///     kind: OpticalThreeAxis
///     params: {count: 41, spacing_px: 34, roi_radius_px: 13, touch_force_n: 0.5,
///              over_force_n: 1.8, dr_m: 4.0e-6}

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pipeline/stage.h"
#include "stages/tactile/optical_image.h"
#include "stages/tactile/optical_sensor.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// Per-element forces and flags of one image.
struct OpticalForces {
  static constexpr std::string_view kTypeName = "OpticalForces";

  struct Element {
    double integrated_grey = 0;  ///< ∫Δg dS over the contact area, grey level·m²
    double linear_force_n = 0;   ///< P = C_v ∫Δg dS, before the material function
    std::int32_t contact_pixels = 0;
    double centroid_x_px = 0;  ///< grey-value centroid (nominal centre when no contact)
    double centroid_y_px = 0;
    double displacement_x_px = 0;  ///< centroid displacement since contact was made
    double displacement_y_px = 0;
    double displacement_x_m = 0;
    double displacement_y_m = 0;
    double velocity_x_m_s = 0;  ///< centroid velocity (0 unless in contact for two frames)
    double velocity_y_m_s = 0;
    /// Three-axis force in the element's frame: x, y shear along the image axes, z the
    /// normal force (pressing in is positive), N.
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
    std::uint32_t flags = 0;  ///< TactileFlag bits: TOUCH, SLIP, OVER
  };

  std::uint32_t sensor_id = 0;
  std::int32_t count = 0;
  bool baseline_ready = false;
  std::uint32_t flags = 0;  ///< TactileFlag bits of the array
  /// The element with the largest normal force while in contact, else −1.
  std::int32_t max_force_element = -1;
  /// Unit direction in S to move the sensor to re-push at that element: along its
  /// outward normal, into the object (zero when there is no contact).
  Eigen::Vector3d repush_direction_S = Eigen::Vector3d::Zero();
  double total_normal_n = 0;
  StiffnessClass stiffness = StiffnessClass::kUnknown;
  std::array<Element, kMaxOpticalElements> elements{};
};

struct OpticalThreeAxisParams {
  OpticalSensorParams sensor;
  std::int64_t sensor_id = 0;
  double roi_radius_px = 13;
  std::int64_t baseline_frames = 10;
  double grey_threshold = 3;
  std::string shear_reference = "touch";
  double contact_force_n = 0.1;
  double touch_force_n = 0.5;
  double over_force_n = 1.8;
  double dr_m = 4e-6;
  double slip_sample_period_s = 0;
  double soft_delta_n = 0.08;
  double progress_time_s = 0.1;

  template <class V>
  void Visit(V& v) {
    sensor.Visit(v);
    v("sensor_id", sensor_id, "copied into every output").InRange(0, 4294967295);
    v("roi_radius_px", roi_radius_px, "radius of each element's region of interest")
        .AtLeast(1)
        .Satisfies(
            "at most half the smallest distance between element centres (regions of "
            "interest must not overlap)",
            [this](double r) { return RoisApart(r); })
        .Satisfies("small enough that every element's region of interest lies inside the image",
                   [this](double r) { return RoisInsideImage(r); });
    v("baseline_frames", baseline_frames, "no-contact frames averaged into the baseline")
        .InRange(1, 100000);
    v("grey_threshold", grey_threshold, "Δg above which a pixel is contact area, grey levels")
        .NonNegative()
        .Below(255);
    v("shear_reference", shear_reference,
      "centroid origin of shear: touch (where contact was made) or layout (nominal centre)")
        .OneOf({"touch", "layout"});
    v("contact_force_n", contact_force_n, "an element is in contact from this normal force")
        .Positive();
    v("touch_force_n", touch_force_n, "F_L: TOUCH from this normal force")
        .AtLeastField(contact_force_n, "contact_force_n");
    v("over_force_n", over_force_n, "F_H: OVER from this normal force")
        .AboveField(touch_force_n, "touch_force_n");
    v("dr_m", dr_m, "dr: SLIP when the centroid moves more than this per frame").Positive();
    v("slip_sample_period_s", slip_sample_period_s,
      "if > 0, SLIP when the centroid speed exceeds dr / this; 0: per frame, as the paper")
        .NonNegative();
    v("soft_delta_n", soft_delta_n, "ΔF below which the object is soft").Positive();
    v("progress_time_s", progress_time_s, "Δt after touching over which ΔF is measured").Positive();
  }

 private:
  // The rules on the regions of interest, checked once the sensor's rules and
  // roi_radius_px >= 1 hold (before that they hold trivially: those rules report).
  bool RoisApart(double r) const;
  bool RoisInsideImage(double r) const;
};

/// The pure algorithm: images in, forces out; no ports, no threads.
class OpticalThreeAxisEstimator {
 public:
  /// `p` must have passed ValidateParams. Allocates the ROI tables; Update never allocates.
  explicit OpticalThreeAxisEstimator(const OpticalThreeAxisParams& p);

  /// Processes one image taken at `t_ns`. Returns false, changing nothing, when the image
  /// is not image_width_px × image_height_px.
  bool Update(const GreyImage& image, std::int64_t t_ns, OpticalForces& out);
  /// Starts capturing a new baseline with the next image.
  void ResetBaseline();

  bool baseline_ready() const { return baseline_seen_ >= p_.baseline_frames; }
  const OpticalLayout& layout() const { return layout_; }

 private:
  struct ElementState {
    bool in_contact = false;
    bool has_previous = false;  ///< previous frame was in contact too
    Eigen::Vector2d reference_px = Eigen::Vector2d::Zero();
    Eigen::Vector2d previous_px = Eigen::Vector2d::Zero();
  };

  void AccumulateBaseline(const GreyImage& image);
  void UpdateElement(int i, const GreyImage& image, double dt_s, OpticalForces::Element& e);
  void UpdateArray(std::int64_t t_ns, OpticalForces& out);

  /// One row of an element's region of interest: `length` contiguous pixels.
  struct RoiRow {
    std::int32_t pixel_begin;     ///< index y·width + x of the row's first pixel
    std::int32_t baseline_begin;  ///< index of its first pixel in baseline_
    std::int32_t length;
    std::int32_t x_offset_px;  ///< x of the first pixel − the element's origin column
    std::int32_t y_offset_px;  ///< y − the element's origin row
  };
  /// Baselines are kept in 1/16 grey levels, so the hot loop is integer arithmetic (exact,
  /// and the compiler may reorder it into vector instructions).
  static constexpr int kBaselineShift = 4;

  OpticalThreeAxisParams p_;
  OpticalLayout layout_;
  OpticalMaterialFunction material_;
  bool reference_at_touch_ = true;
  double pixel_area_m2_ = 0;
  std::int32_t threshold_fixed_ = 0;  ///< grey_threshold in 1/16 grey levels, floored
  // Rows of every element, element after element: element i owns rows
  // [row_begin_[i], row_begin_[i + 1]); its origin is the pixel origin_px_[i].
  std::array<std::int32_t, kMaxOpticalElements + 1> row_begin_{};
  std::array<Eigen::Vector2i, kMaxOpticalElements> origin_px_{};
  std::vector<RoiRow> rows_;
  std::vector<std::int32_t> baseline_sum_;  ///< sum of the baseline frames per ROI pixel
  std::vector<std::int16_t> baseline_;      ///< mean, in 1/16 grey levels
  std::int64_t baseline_seen_ = 0;
  std::array<ElementState, kMaxOpticalElements> state_{};
  std::int64_t previous_t_ns_ = 0;
  bool has_previous_t_ = false;
  // Stiffness class: force and time when the array started touching.
  bool touching_ = false;
  std::int64_t touch_t_ns_ = 0;
  double touch_force_n_ = 0;
  StiffnessClass stiffness_ = StiffnessClass::kUnknown;
};

class OpticalThreeAxis final : public StageOf<OpticalThreeAxis> {
 public:
  using Params = OpticalThreeAxisParams;
  static constexpr std::string_view kKind = "OpticalThreeAxis";
  static constexpr std::string_view kDoc =
      "three-axis force, slip and flags per element of an optical tactile sensor";

  explicit OpticalThreeAxis(const Params& p) : estimator_(p) {}
  void Process() override;

  const OpticalThreeAxisEstimator& estimator() const { return estimator_; }

  InputPort<GreyImage> images{*this, "images"};
  OutputPort<OpticalForces> forces{*this, "forces"};

 private:
  OpticalThreeAxisEstimator estimator_;
  Message<GreyImage> message_;
  OpticalForces forces_;
};

}  // namespace vtp
