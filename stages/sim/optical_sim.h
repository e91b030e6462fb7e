#pragma once
/// @file
/// OpticalSim: camera images of an optical three-axis tactile sensor under a scripted
/// load, with ground truth.
///
/// Each loaded element is a bright disc on a dark, slightly graded background. Its area
/// is what the estimator's calibration implies for its normal force F, so that
/// OpticalThreeAxis, given the same sensor parameters, recovers F:
///   P = material⁻¹(F),  area = P / (C_v · spot_grey · pixel_size²).
/// Its centre moves from the element's nominal centre by shear / shear_stiffness (plus,
/// while slipping, the distance slipped). Each pixel gets spot_grey times the exact area
/// of the disc inside it (so a spot's pixels sum to its area at any size and sub-pixel
/// position); then the image is optionally blurred (Gaussian, sigma blur_px), Gaussian
/// noise is added and the result is rounded to 8 bits. Random numbers come from
/// vtp::Random, so a seed gives the same images on every platform.
///
/// The script, repeated: rest (no contact; the estimator takes its baseline here, so
/// rest_s · rate_hz must cover its baseline_frames), press (force ramps up), hold, shear
/// (shear ramps up along shear_direction_rad), slip (the spots travel at slip_speed_m_s
/// along that direction), release (force and shear ramp down). The object touches a
/// paraboloid footprint: element i carries peak_force_n · max(0, 1 − (d_i /
/// footprint_radius_px)²), d_i its distance from the contact centre, and shear in
/// proportion to its normal force.
///
/// Ports: out `images` (GreyImage), out `truth` (OpticalTruth).
///
///   dome_camera:
///     kind: OpticalSim
///     params: {rate_hz: 100, seed: 1, peak_force_n: 1.5, peak_shear_n: 0.3}

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "pipeline/stage.h"
#include "stages/sim/random.h"
#include "stages/tactile/optical_image.h"
#include "stages/tactile/optical_sensor.h"

namespace vtp {

/// What the simulator knows to be true about each element at one instant.
struct OpticalTruth {
  static constexpr std::string_view kTypeName = "OpticalTruth";
  enum class Phase : std::uint8_t { kRest, kPress, kHold, kShear, kSlip, kRelease };
  struct Element {
    double normal_n = 0;
    double shear_x_n = 0;    ///< along image x
    double shear_y_n = 0;    ///< along image y
    double centre_x_px = 0;  ///< where the spot is rendered
    double centre_y_px = 0;
    double radius_px = 0;  ///< radius of the disc of the spot's area (0: no spot)
    bool slipping = false;
  };
  Phase phase = Phase::kRest;
  std::int32_t count = 0;
  std::int32_t max_force_element = -1;  ///< −1 when nothing touches
  std::array<Element, kMaxOpticalElements> elements{};
};

/// A load to render: per element normal force, shear force and distance slipped.
struct OpticalLoad {
  struct Element {
    double normal_n = 0;
    double shear_x_n = 0;
    double shear_y_n = 0;
    double slip_x_m = 0;  ///< extra spot displacement while slipping
    double slip_y_m = 0;
    bool slipping = false;
  };
  std::array<Element, kMaxOpticalElements> elements{};
};

struct OpticalSimParams {
  OpticalSensorParams sensor;
  double rate_hz = 100;
  std::int64_t seed = 1;
  std::int64_t camera_id = 0;
  double background_grey = 20;
  double background_ramp_grey = 10;
  double spot_grey = 160;
  double noise_grey = 1.0;
  double blur_px = 0.8;
  double rest_s = 0.2;
  double press_s = 0.5;
  double hold_s = 0.2;
  double shear_s = 0.5;
  double slip_s = 0.1;
  double release_s = 0.5;
  double peak_force_n = 1.5;
  double peak_shear_n = 0.3;
  double shear_direction_rad = 0.5;
  double slip_speed_m_s = 0.001;
  double footprint_radius_px = 80;
  double contact_x_px = 0;
  double contact_y_px = 0;

  template <class V>
  void Visit(V& v) {
    sensor.Visit(v);
    v("rate_hz", rate_hz, "frame rate").Positive().AtMost(1e5);
    v("seed", seed, "random seed: the same seed gives the same images");
    v("camera_id", camera_id, "copied into every image").InRange(0, 4294967295);
    v("background_grey", background_grey, "grey level of the unloaded image at x = 0")
        .InRange(0.0, 255.0);
    v("background_ramp_grey", background_ramp_grey,
      "background rise from left to right edge (uneven lighting the baseline removes)")
        .NonNegative();
    v("spot_grey", spot_grey, "Δg of a contact spot over the background, grey levels")
        .Positive()
        .Satisfies(
            "such that background_grey + background_ramp_grey + spot_grey <= 255 (a saturated "
            "spot no longer integrates to its force)",
            [this](double g) { return background_grey + background_ramp_grey + g <= 255; });
    v("noise_grey", noise_grey, "standard deviation of pixel noise, grey levels").NonNegative();
    v("blur_px", blur_px, "Gaussian blur sigma; 0: none").InRange(0.0, 5.0);
    v("rest_s", rest_s, "script: no contact (the estimator's baseline)")
        .NonNegative()
        .Satisfies("such that the script's phases add up to more than 0 s", [this](double r) {
          return r + press_s + hold_s + shear_s + slip_s + release_s > 0;
        });
    v("press_s", press_s, "script: normal force ramps up").NonNegative();
    v("hold_s", hold_s, "script: normal force held").NonNegative();
    v("shear_s", shear_s, "script: shear ramps up").NonNegative();
    v("slip_s", slip_s, "script: spots slide at slip_speed_m_s").NonNegative();
    v("release_s", release_s, "script: force and shear ramp down").NonNegative();
    v("peak_force_n", peak_force_n, "normal force on an element at the contact centre")
        .NonNegative();
    v("peak_shear_n", peak_shear_n, "shear on an element carrying peak_force_n").NonNegative();
    v("shear_direction_rad", shear_direction_rad, "shear direction from image +x toward +y");
    v("slip_speed_m_s", slip_speed_m_s, "speed of the spots while slipping").NonNegative();
    v("footprint_radius_px", footprint_radius_px, "radius of the loaded footprint").Positive();
    v("contact_x_px", contact_x_px, "contact centre, x offset from the layout centre");
    v("contact_y_px", contact_y_px, "contact centre, y offset from the layout centre");
  }
};

/// The pure model: images and truth for a load, or for the script at a time.
class OpticalSimModel {
 public:
  /// `p` must have passed ValidateParams. Allocates the render buffers.
  explicit OpticalSimModel(const OpticalSimParams& p);

  /// The scripted load at `t_s` since the start, and its phase.
  OpticalTruth::Phase ScriptedLoad(double t_s, OpticalLoad& load) const;
  /// Renders `load` into `image` and describes it in `truth`. Never allocates.
  void Render(const OpticalLoad& load, GreyImage& image, OpticalTruth& truth);
  /// Renders the script at `t_s`.
  void Render(double t_s, GreyImage& image, OpticalTruth& truth);

  /// Spot area for a normal force, px².
  double SpotAreaPx2(double normal_n) const;
  const OpticalLayout& layout() const { return layout_; }
  double script_period_s() const { return period_s_; }

 private:
  void DrawSpot(double cx, double cy, double area_px2);
  void Blur();

  OpticalSimParams p_;
  OpticalLayout layout_;
  OpticalMaterialFunction material_;
  Random random_;
  double period_s_ = 0;
  std::vector<float> signal_;   ///< Δg before noise, width × height
  std::vector<float> scratch_;  ///< blur pass
  std::vector<float> kernel_;   ///< blur kernel, 2·radius + 1 taps
};

class OpticalSim final : public StageOf<OpticalSim> {
 public:
  using Params = OpticalSimParams;
  static constexpr std::string_view kKind = "OpticalSim";
  static constexpr std::string_view kDoc =
      "camera images of an optical three-axis tactile sensor under a scripted load, with "
      "ground truth";

  explicit OpticalSim(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override;

  OutputPort<GreyImage> images{*this, "images"};
  OutputPort<OpticalTruth> truth{*this, "truth"};

 private:
  OpticalSimModel model_;
  std::int64_t period_ns_;
  std::int64_t start_ns_ = -1;
  GreyImage image_;
  OpticalTruth truth_;
};

}  // namespace vtp
