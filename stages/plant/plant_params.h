#pragma once
/// @file
/// Parameters of the closed-loop plant (PlantModel and the PlantSim stage). One struct,
/// so the YAML reader, `vtpipe stages`, the model and the stage read the same names.

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// The grasped object's shape.
enum class PlantObjectShape : std::uint8_t {
  kCylinder,  ///< solid cylinder
  kTube,      ///< thin-walled tube: the cylinder's geometry, a shell's mass
  kCup,       ///< paper cup: a compliant wall in series with the pad, a light shell
  kPrism,     ///< tapered square prism: face contacts (stages/plant/prism_contact.h)
};

/// The fingertip carrying each tactile array.
enum class FingertipShape : std::uint8_t {
  kFlat,      ///< flat pad: the array lies in the pad's plane
  kCylinder,  ///< cylindrical fingertip, axis along the array's rows (the grasping paper)
};

inline constexpr std::string_view kPlantObjectNames = "cylinder, tube, cup, prism";
inline constexpr std::string_view kFingertipNames = "flat, cylinder";
bool ParsePlantObject(std::string_view name, PlantObjectShape& out);
bool ParseFingertip(std::string_view name, FingertipShape& out);

struct PlantParams {
  // ---- timing ----
  double control_rate_hz = 250;
  int tactile_every = 1;
  int object_pose_every = 8;
  // ---- object on its mount ----
  std::string object = "cylinder";
  double object_radius_m = 0.02;
  double object_height_m = 0.1;
  double tube_wall_m = 0.001;
  double prism_taper_rad = 0.05;
  double prism_face_stiffness_pa_m = 3e5;
  double object_density_kg_m3 = 700;
  double added_mass_kg = 0;
  std::vector<double> added_mass_schedule;
  double pour_s = 0;
  double cup_mass_kg = 0.004;
  double cup_wall_stiffness_n_m = 300;
  double cup_crush_deflection_m = 0.004;
  double mount_x_m = 0;
  double mount_y_m = 0;
  // ---- arm and gripper ----
  double tool_x_m = 0;
  double tool_y_m = 0;
  double tool_z_m = 0.05;
  double tool_roll_rad = 0;
  double tool_pitch_rad = 0;
  double tool_yaw_rad = 0;
  double opening_m = 0.06;
  double max_opening_m = 0.1;
  // ---- contact ----
  std::string fingertip = "flat";
  double fingertip_radius_m = 0;
  double contact_stiffness_n_m = 1000;
  double tangential_stiffness_n_m = 1000;
  double friction_coefficient = 0.5;
  double gravity_m_s2 = 9.81;
  // ---- tactile arrays ----
  int rows = 16;
  int cols = 16;
  double pitch_m = 0.005;
  double line_half_width_m = 0.002;
  double reference_force_n = 2.0;
  std::int64_t seed = 1;
  bool ideal = false;

  template <class V>
  void Visit(V& v) {
    v("control_rate_hz", control_rate_hz, "plant step rate (the control rate)").Positive();
    v("tactile_every", tactile_every, "render the tactile frames every n-th step").AtLeast(1);
    v("object_pose_every", object_pose_every,
      "publish the exact object pose (object_pose) every n-th step (8: ≈ a 30 Hz camera)")
        .AtLeast(1);
    v("object", object,
      "grasped object: cylinder | tube (shell mass) | cup (compliant wall, light) | prism "
      "(tapered square prism, flat pads)")
        .OneOf({"cylinder", "tube", "cup", "prism"});
    v("object_radius_m", object_radius_m,
      "object's outer radius (prism: half its side at mid-height)")
        .Positive();
    v("object_height_m", object_height_m, "object's height (its axis is its z)").Positive();
    v("tube_wall_m", tube_wall_m, "tube: wall thickness")
        .Satisfies("finite, > 0 m and at most object_radius_m with object: tube",
                   [this](double x) { return object != "tube" || TubeWallFits(x); });
    v("prism_taper_rad", prism_taper_rad,
      "prism: each side face's inclination to the axis (> 0: wider at the base)")
        .Satisfies(
            "finite, with both end faces wider than 0 with object: prism "
            "(|tan| · object_height_m < 2 · object_radius_m, |prism_taper_rad| < 1 rad)",
            [this](double x) { return object != "prism" || PrismTaperFits(x); });
    v("prism_face_stiffness_pa_m", prism_face_stiffness_pa_m,
      "prism: pad pressure per metre of face penetration (at 3e5, 1 N over a 40 × 80 mm "
      "face sinks 1 mm, like the line contact at 1000 N/m)")
        .Satisfies("finite and > 0 Pa/m with object: prism",
                   [this](double x) { return object != "prism" || (std::isfinite(x) && x > 0); });
    v("object_density_kg_m3", object_density_kg_m3, "density of the object's material").Positive();
    v("added_mass_kg", added_mass_kg, "mass added to the object (payload, water)").NonNegative();
    v("added_mass_schedule", added_mass_schedule,
      "pairs time_s, kg: from time_s on that much more mass (water poured in), cumulative")
        .Satisfies("pairs time_s, kg (an even count of numbers)",
                   [](const std::vector<double>& s) { return s.size() % 2 == 0; })
        .Satisfies(
            "pairs whose times are finite, >= 0 and non-decreasing and whose masses are "
            "finite and >= 0",
            [](const std::vector<double>& s) { return MassScheduleOrdered(s); });
    v("pour_s", pour_s, "each scheduled addition ramps in linearly over this time; 0: a step")
        .NonNegative();
    v("cup_mass_kg", cup_mass_kg, "cup: the empty cup's mass (its density is not used)").Positive();
    v("cup_wall_stiffness_n_m", cup_wall_stiffness_n_m,
      "cup: wall stiffness, in series with contact_stiffness_n_m")
        .Positive();
    v("cup_crush_deflection_m", cup_crush_deflection_m,
      "cup: wall deflection beyond which the cup is crushed (latched in the truth)")
        .Positive();
    v("mount_x_m", mount_x_m, "mount (F/T sensor origin, object base centre) x in W").Finite();
    v("mount_y_m", mount_y_m, "mount y in W (the mount's top is at z = 0)").Finite();
    v("tool_x_m", tool_x_m, "initial tool frame T origin x in W").Finite();
    v("tool_y_m", tool_y_m, "initial tool y in W").Finite();
    v("tool_z_m", tool_z_m, "initial tool z in W").Finite();
    v("tool_roll_rad", tool_roll_rad, "initial tool rotation R_WT = Rz(yaw)·Ry(pitch)·Rx(roll)")
        .Finite();
    v("tool_pitch_rad", tool_pitch_rad, "initial tool pitch").Finite();
    v("tool_yaw_rad", tool_yaw_rad, "initial tool yaw").Finite();
    v("opening_m", opening_m, "initial distance between the finger pads (along y of T)")
        .NonNegative()
        .AtMostField(max_opening_m, "max_opening_m");
    v("max_opening_m", max_opening_m, "gripper's widest opening").Positive();
    v("fingertip", fingertip, "fingertip under each array: flat | cylinder")
        .OneOf({"flat", "cylinder"})
        .Satisfies(
            "flat with object: prism (face contacts on a cylindrical fingertip are not "
            "modelled)",
            [this](const std::string& f) { return object != "prism" || f == "flat"; });
    v("fingertip_radius_m", fingertip_radius_m,
      "cylinder fingertip radius; 0 wraps the columns once round (cols × pitch = 2π·radius)")
        .NonNegative()
        .Below(1)
        .Satisfies(
            "0 or large enough for the columns (cols × pitch_m) to fit on the circumference "
            "2π·radius with fingertip: cylinder (0 wraps them exactly once)",
            [this](double r) { return fingertip != "cylinder" || ColumnsFitAround(r); });
    v("contact_stiffness_n_m", contact_stiffness_n_m,
      "normal force per metre of pad–object penetration")
        .Positive();
    v("tangential_stiffness_n_m", tangential_stiffness_n_m,
      "sticking contact's tangential force per metre of displacement")
        .Positive();
    v("friction_coefficient", friction_coefficient, "Coulomb friction μ, pad on object")
        .NonNegative();
    v("gravity_m_s2", gravity_m_s2, "gravity along −z of W").NonNegative();
    v("rows", rows, "taxel rows of each array (along y of the sensor)")
        .Satisfies("such that rows, cols >= 1 and rows × cols <= " + std::to_string(kMaxTaxels),
                   [this](int r) { return r >= 1 && cols >= 1 && r * cols <= kMaxTaxels; });
    v("cols", cols, "taxel columns of each array (along x; around a cylinder fingertip)");
    v("pitch_m", pitch_m, "taxel pitch")
        .Positive()
        .Satisfies("such that the array is under 1 m a side (rows, cols × pitch_m < 1 m)",
                   [this](double x) { return rows * x < 1 && cols * x < 1; });
    v("line_half_width_m", line_half_width_m,
      "Hertz half-width of the line contact at reference_force_n (∝ √F)")
        .Positive()
        .Below(1);
    v("reference_force_n", reference_force_n, "force at which line_half_width_m holds")
        .Positive()
        .Below(1e4);
    v("seed", seed, "random seed of the arrays' calibration and noise (right = seed + 1)");
    v("ideal", ideal, "tactile arrays without non-idealities (spread, noise, drift, faults)");
  }

  /// The conditional rules' conditions, for Visit.
  bool TubeWallFits(double wall_m) const;
  bool PrismTaperFits(double taper_rad) const;
  bool ColumnsFitAround(double radius_m) const;
  static bool MassScheduleOrdered(const std::vector<double>& schedule);
};

}  // namespace vtp
