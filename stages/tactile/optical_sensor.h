#pragma once
/// @file
/// What the optical three-axis tactile sensor and its simulator agree on: the image
/// size, where the rubber sensing elements appear in the image, the grey-value-to-force
/// calibration (C_v and the piecewise-linear material function) and the shear stiffness.
///
/// OpticalThreeAxis (the estimator) and OpticalSim (the renderer) both embed
/// OpticalSensorParams, so a graph gives the two stages the same values and the sim's
/// ground truth checks the estimate.
///
/// Frames. Image coordinates are pixels, x along columns and y along rows, with pixel
/// (x, y) centred at (x, y). The sensor frame S has x along the image x axis, y along
/// the image y axis and z = x × y, which points from the camera through the dome toward
/// the object: the outward normal at the dome's apex.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/params.h"

namespace vtp {

/// Most elements an optical sensor may have (the paper's has 41).
inline constexpr int kMaxOpticalElements = 64;

/// How element centres are laid out around (centre_x_px, centre_y_px).
enum class OpticalLayoutKind : std::uint8_t {
  kRings,  ///< one centre element, then rings k = 1, 2, … of 8k at radius k·spacing; the
           ///< last ring holds what is left (41 → 1 + 8 + 16 + 16), evenly spaced
  kHex,    ///< hexagonal lattice points of pitch `spacing`, nearest the centre first
  kGrid,   ///< ⌈√count⌉ columns, row by row, centred
};

/// Whether OpticalMaterialFunction::Parse accepts `text`.
bool OpticalMaterialFunctionIsValid(std::string_view text);

struct OpticalSensorParams {
  std::int32_t image_width_px = 320;
  std::int32_t image_height_px = 240;
  std::string layout = "rings";
  std::int32_t count = 41;
  double spacing_px = 34;
  double centre_x_px = 159.5;
  double centre_y_px = 119.5;
  double dome_radius_px = 120;
  double pixel_size_m = 5e-5;
  double c_v = 32000;
  std::string material_breakpoints = "0:0, 0.5:0.4, 1:0.9, 2:2, 4:4.6";
  double shear_stiffness_n_m = 3000;

  template <class V>
  void Visit(V& v) {
    v("image_width_px", image_width_px, "image columns")
        .AtLeast(8)
        .Satisfies("such that image_width_px·image_height_px <= 320·240 (GreyImage capacity)",
                   [this](std::int32_t w) {
                     return static_cast<std::int64_t>(w) * image_height_px <= 320 * 240;
                   });
    v("image_height_px", image_height_px, "image rows").AtLeast(8);
    v("layout", layout, "element layout: rings, hex or grid").OneOf({"rings", "hex", "grid"});
    v("count", count, "number of sensing elements (1..64)").InRange(1, kMaxOpticalElements);
    v("spacing_px", spacing_px, "ring pitch (rings) or element pitch (hex, grid)")
        .Positive()
        .Satisfies("small enough that every element centre lies inside the image",
                   [this](double) { return ElementsInsideImage(); });
    v("centre_x_px", centre_x_px, "image x of the layout centre");
    v("centre_y_px", centre_y_px, "image y of the layout centre");
    v("dome_radius_px", dome_radius_px,
      "image radius of the hemispherical dome, for element normals; 0: flat sensor")
        .NonNegative()
        .Satisfies("0 (flat) or large enough that every element lies within the dome's rim",
                   [this](double) { return ElementsOnDome(); });
    v("pixel_size_m", pixel_size_m, "size of one pixel on the sensing surface")
        .Positive()
        .Below(1e-2);
    v("c_v", c_v,
      "C_v in P = C_v ∫Δg dS: newtons per grey level·m² (P is the linear force estimate)")
        .Positive();
    v("material_breakpoints", material_breakpoints,
      "material function F(P) as 'P:F, P:F, …' in N, from 0:0, strictly increasing")
        .Satisfies("2..16 breakpoints 'P:F, P:F, …', the first 0:0, strictly increasing in P and F",
                   [](const std::string& text) { return OpticalMaterialFunctionIsValid(text); });
    v("shear_stiffness_n_m", shear_stiffness_n_m,
      "tangential stiffness of an element: shear force per metre of centroid displacement")
        .Positive();
  }
  /// Whether OpticalLayout can place the elements (a known layout, count in 1..64,
  /// spacing_px finite and > 0); the rules that need the element centres hold trivially
  /// when it cannot (the rules of those fields report the problem).
  bool LayoutIsComputable() const;

 private:
  bool ElementsInsideImage() const;
  bool ElementsOnDome() const;
};

/// A piecewise-linear, strictly increasing function through (0, 0), extended linearly
/// beyond its first and last segments; fixed capacity, so evaluating never allocates.
class OpticalMaterialFunction {
 public:
  static constexpr int kMaxPoints = 16;

  /// Parses "x:y, x:y, …". Throws ConfigError(field) unless there are 2..16 points, the
  /// first is 0:0 and both x and y strictly increase.
  static OpticalMaterialFunction Parse(std::string_view text, const std::string& field);

  double Eval(double x) const;
  /// The x at which Eval(x) == y.
  double Inverse(double y) const;
  int size() const { return size_; }

 private:
  static double Interpolate(const std::array<double, kMaxPoints>& from,
                            const std::array<double, kMaxPoints>& to, int n, double v);
  std::array<double, kMaxPoints> x_{};
  std::array<double, kMaxPoints> y_{};
  int size_ = 0;
};

/// Parses the `layout` parameter; throws ConfigError("layout") on an unknown name.
OpticalLayoutKind ParseOpticalLayoutKind(const std::string& name);

/// Element centres in the image and element normals in the sensor frame.
class OpticalLayout {
 public:
  /// `p` must have passed ValidateParams.
  explicit OpticalLayout(const OpticalSensorParams& p);

  int count() const { return count_; }
  /// Nominal centre of element i in the image (where its spot is with no shear), px.
  const Eigen::Vector2d& centre_px(int i) const { return centre_px_[Index(i)]; }
  /// Outward unit normal of element i in S (z on a flat sensor).
  const Eigen::Vector3d& normal_S(int i) const { return normal_S_[Index(i)]; }
  /// Smallest distance between two element centres, px (infinity for one element).
  double MinDistancePx() const;

 private:
  static std::size_t Index(int i) { return static_cast<std::size_t>(i); }
  int count_ = 0;
  std::array<Eigen::Vector2d, kMaxOpticalElements> centre_px_{};
  std::array<Eigen::Vector3d, kMaxOpticalElements> normal_S_{};
};

}  // namespace vtp
