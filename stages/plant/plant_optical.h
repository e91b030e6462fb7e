#pragma once
/// @file
/// PlantOptical: the camera-read optical three-axis sensor (OpticalSimModel) on one of
/// PlantSim's fingers. Every `every`-th PlantTruth it turns that finger's contact into a
/// per-element load and renders the sensor's grey image, for OpticalThreeAxis.
///
/// The sensor is flat (use `dome_radius_px: 0`) and sits on the pad with its layout
/// centre at the pad's centre plus (`offset_x_m`, `offset_y_m`); image x runs along the
/// pad's x, image y along its y, `pixel_size_m` per pixel. Element i at pad point q_i
/// carries the share of the contact's normal force that the line contact's pressure
///   w_i = √max(0, 1 − (u_i/l)² − (v_i/b)²)
/// gives it (u along the line, v across; l half the line's length on the pad; b the
/// Hertz half-width `line_half_width_m`·√(F/`reference_force_n`), at least
/// `min_half_width_m` so that a thin line still loads the row of feelers under it),
/// normalised over the elements, and the same share of the shear the object applies to
/// the pad (−friction, in the pad's x, y). While the contact slips, each loaded feeler's
/// tip is dragged along with the surface and snaps back every `feeler_travel_m` (stick-
/// slip of the feelers under a sliding object), so its spot moves as OpticalSim's slip
/// phase moves it.
///
/// Ports: in `truth` (PlantTruth, queue); out `images` (GreyImage), `optical_truth`
/// (OpticalTruth).
///
///   left_optical:
///     kind: PlantOptical
///     params: {finger: 0, every: 2, dome_radius_px: 0}

#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/stage.h"
#include "stages/plant/plant_types.h"
#include "stages/sim/optical_sim.h"
#include "stages/tactile/optical_image.h"

namespace vtp {

struct PlantOpticalParams {
  OpticalSimParams optical;
  std::int64_t finger = 0;
  std::int64_t every = 2;
  double offset_x_m = 0;
  double offset_y_m = 0;
  std::int64_t rows = 16;  ///< the plant's array geometry, to find the pad's centre
  std::int64_t cols = 16;
  double pitch_m = 0.005;
  double line_half_width_m = 0.002;
  double reference_force_n = 2.0;
  double min_half_width_m = 0.0012;
  double feeler_travel_m = 3e-4;

  template <class V>
  void Visit(V& v) {
    optical.Visit(v);
    v("finger", finger, "PlantSim finger: 0 left, 1 right")
        .Satisfies("0 (left) or 1 (right)", [](std::int64_t f) { return f == 0 || f == 1; });
    v("every", every, "render every n-th plant step (2 at 250 Hz: 125 Hz)").AtLeast(1);
    v("offset_x_m", offset_x_m, "layout centre from the pad's centre along its x").Finite();
    v("offset_y_m", offset_y_m, "layout centre from the pad's centre along its y").Finite();
    v("rows", rows, "PlantSim's rows (the pad's size)")
        .Satisfies("such that rows and cols are >= 1",
                   [this](std::int64_t r) { return r >= 1 && cols >= 1; });
    v("cols", cols, "PlantSim's cols");
    v("pitch_m", pitch_m, "PlantSim's pitch_m").Positive();
    v("line_half_width_m", line_half_width_m, "PlantSim's line_half_width_m").Positive();
    v("reference_force_n", reference_force_n, "PlantSim's reference_force_n").Positive();
    v("min_half_width_m", min_half_width_m, "narrowest footprint across the line").Positive();
    v("feeler_travel_m", feeler_travel_m,
      "while slipping a feeler's tip is dragged this far, then snaps back")
        .Positive();
  }
};

class PlantOptical final : public StageOf<PlantOptical> {
 public:
  using Params = PlantOpticalParams;
  static constexpr std::string_view kKind = "PlantOptical";
  static constexpr std::string_view kDoc =
      "the optical three-axis sensor's camera image of a PlantSim finger's contact";

  explicit PlantOptical(const Params& p);
  void Start() override;
  void Process() override;

  /// The per-element load for finger contact `c` with pad shear `shear_n` (pure, for tests).
  void LoadFor(const PlantContactTruth& c, const Eigen::Vector2d& shear_n, OpticalLoad& load) const;

  InputPort<PlantTruth> truth_in{*this, "truth"};
  OutputPort<GreyImage> images{*this, "images"};
  OutputPort<OpticalTruth> optical_truth{*this, "optical_truth"};

 private:
  void Track(const PlantTruth& t);

  Params p_;
  std::optional<OpticalSimModel> model_;
  Message<PlantTruth> in_;
  std::int64_t steps_ = 0;
  bool had_contact_ = false;
  Eigen::Vector2d last_xy_m_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d dragged_m_ = Eigen::Vector2d::Zero();  ///< feeler tip travel while slipping
  OpticalLoad load_;
  GreyImage image_;
  OpticalTruth truth_;
};

}  // namespace vtp
