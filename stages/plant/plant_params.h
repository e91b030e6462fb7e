#pragma once
/// @file
/// Parameters of the closed-loop plant (PlantModel and the PlantSim stage). One struct,
/// so the YAML reader, `vtpipe stages`, the model and the stage read the same names.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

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
    v("control_rate_hz", control_rate_hz, "plant step rate (the control rate)");
    v("tactile_every", tactile_every, "render the tactile frames every n-th step");
    v("object_pose_every", object_pose_every,
      "publish the exact object pose (object_pose) every n-th step (8: ≈ a 30 Hz camera)");
    v("object", object,
      "grasped object: cylinder | tube (shell mass) | cup (compliant wall, light) | prism "
      "(tapered square prism, flat pads)");
    v("object_radius_m", object_radius_m,
      "object's outer radius (prism: half its side at mid-height)");
    v("object_height_m", object_height_m, "object's height (its axis is its z)");
    v("tube_wall_m", tube_wall_m, "tube: wall thickness");
    v("prism_taper_rad", prism_taper_rad,
      "prism: each side face's inclination to the axis (> 0: wider at the base)");
    v("prism_face_stiffness_pa_m", prism_face_stiffness_pa_m,
      "prism: pad pressure per metre of face penetration (at 3e5, 1 N over a 40 × 80 mm "
      "face sinks 1 mm, like the line contact at 1000 N/m)");
    v("object_density_kg_m3", object_density_kg_m3, "density of the object's material");
    v("added_mass_kg", added_mass_kg, "mass added to the object (payload, water)");
    v("added_mass_schedule", added_mass_schedule,
      "pairs time_s, kg: from time_s on that much more mass (water poured in), cumulative");
    v("pour_s", pour_s, "each scheduled addition ramps in linearly over this time; 0: a step");
    v("cup_mass_kg", cup_mass_kg, "cup: the empty cup's mass (its density is not used)");
    v("cup_wall_stiffness_n_m", cup_wall_stiffness_n_m,
      "cup: wall stiffness, in series with contact_stiffness_n_m");
    v("cup_crush_deflection_m", cup_crush_deflection_m,
      "cup: wall deflection beyond which the cup is crushed (latched in the truth)");
    v("mount_x_m", mount_x_m, "mount (F/T sensor origin, object base centre) x in W");
    v("mount_y_m", mount_y_m, "mount y in W (the mount's top is at z = 0)");
    v("tool_x_m", tool_x_m, "initial tool frame T origin x in W");
    v("tool_y_m", tool_y_m, "initial tool y in W");
    v("tool_z_m", tool_z_m, "initial tool z in W");
    v("tool_roll_rad", tool_roll_rad, "initial tool rotation R_WT = Rz(yaw)·Ry(pitch)·Rx(roll)");
    v("tool_pitch_rad", tool_pitch_rad, "initial tool pitch");
    v("tool_yaw_rad", tool_yaw_rad, "initial tool yaw");
    v("opening_m", opening_m, "initial distance between the finger pads (along y of T)");
    v("max_opening_m", max_opening_m, "gripper's widest opening");
    v("fingertip", fingertip, "fingertip under each array: flat | cylinder");
    v("fingertip_radius_m", fingertip_radius_m,
      "cylinder fingertip radius; 0 wraps the columns once round (cols × pitch = 2π·radius)");
    v("contact_stiffness_n_m", contact_stiffness_n_m,
      "normal force per metre of pad–object penetration");
    v("tangential_stiffness_n_m", tangential_stiffness_n_m,
      "sticking contact's tangential force per metre of displacement");
    v("friction_coefficient", friction_coefficient, "Coulomb friction μ, pad on object");
    v("gravity_m_s2", gravity_m_s2, "gravity along −z of W");
    v("rows", rows, "taxel rows of each array (along y of the sensor)");
    v("cols", cols, "taxel columns of each array (along x; around a cylinder fingertip)");
    v("pitch_m", pitch_m, "taxel pitch");
    v("line_half_width_m", line_half_width_m,
      "Hertz half-width of the line contact at reference_force_n (∝ √F)");
    v("reference_force_n", reference_force_n, "force at which line_half_width_m holds");
    v("seed", seed, "random seed of the arrays' calibration and noise (right = seed + 1)");
    v("ideal", ideal, "tactile arrays without non-idealities (spread, noise, drift, faults)");
  }
  void Validate() const;
};

}  // namespace vtp
