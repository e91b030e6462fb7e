// The tapered prism: convex-polygon integrals, the face contact against closed forms
// integrated independently (Simpson), and the prism in PlantModel and PlantSim.

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/plant/convex_polygon.h"
#include "stages/plant/plant_model.h"
#include "stages/plant/prism_contact.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

ConvexPolygon Square(double x0, double x1, double y0, double y1) {
  ConvexPolygon p;
  p.Add({x0, y0});
  p.Add({x1, y0});
  p.Add({x1, y1});
  p.Add({x0, y1});
  return p;
}

/// Simpson's rule on n (even) intervals.
template <class F>
double Simpson(F f, double a, double b, int n = 20000) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(a + i * h);
  return sum * h / 3;
}

TEST(ConvexPolygon, LinearFieldIntegralsMatchClosedFormsInEitherOrientation) {
  // p = 2 + 3x − y over [0, 2] × [1, 4]: ∫p = 6·(2 + 3·1 − 2.5) = 15, ∫x p, ∫y p by hand.
  const LinearField p{2, 3, -1};
  ConvexPolygon ccw = Square(0, 2, 1, 4);
  const PatchMoments m = IntegrateLinear(ccw, p);
  EXPECT_NEAR(m.area_m2, 6, 1e-12);
  EXPECT_NEAR(m.force_n, 15, 1e-12);
  // ∫∫ x(2 + 3x − y) = ∫0^2 x(2+3x)·3 − x·7.5 dx = 3(4 + 8) − 15 = 21
  EXPECT_NEAR(m.first_moment_x_n_m, 21, 1e-12);
  // ∫∫ y(2 + 3x − y) = 2·(2·7.5 + 3·2·7.5/2... ) computed: ∫0^2∫1^4 (2y + 3xy − y²)
  const double expected_y = 2 * (15.0) + 3 * 2 * 7.5 - 2 * 21.0;  // 2·∫2y + ∫∫3xy − 2·∫y²
  EXPECT_NEAR(m.first_moment_y_n_m, expected_y, 1e-12);
  ConvexPolygon cw;
  for (int i = 3; i >= 0; --i) cw.Add(ccw.v[static_cast<std::size_t>(i)]);
  const PatchMoments r = IntegrateLinear(cw, p);
  EXPECT_NEAR(r.force_n, m.force_n, 1e-12);
  EXPECT_NEAR(r.first_moment_y_n_m, m.first_moment_y_n_m, 1e-12);
}

TEST(ConvexPolygon, HalfPlaneClipKeepsTheRightSideAndTaxelForcesSumToTheWhole) {
  ConvexPolygon tri = Square(0, 1, 0, 1);
  tri.ClipHalfPlane(-1, -1, 1);  // x + y ≤ 1: the lower-left triangle
  EXPECT_NEAR(IntegrateLinear(tri, {1, 0, 0}).area_m2, 0.5, 1e-15);
  ConvexPolygon gone = Square(0, 1, 0, 1);
  gone.ClipHalfPlane(1, 0, -2);  // x ≥ 2
  EXPECT_TRUE(gone.empty());

  TaxelGeometry grid;
  grid.rows = 6;
  grid.cols = 7;
  grid.pitch_m = 0.005;
  ConvexPolygon region;  // a skew quadrilateral inside the grid
  region.Add({0.001, 0.002});
  region.Add({0.027, 0.004});
  region.Add({0.022, 0.021});
  region.Add({0.004, 0.017});
  const LinearField p{100, 2000, -1500};
  std::vector<double> force(static_cast<std::size_t>(grid.rows * grid.cols), 0.0);
  AddLinearTaxelForces(region, p, grid, force);
  const double total = std::accumulate(force.begin(), force.end(), 0.0);
  EXPECT_NEAR(total, IntegrateLinear(region, p).force_n, 1e-12 * std::abs(total));
  EXPECT_GT(*std::max_element(force.begin(), force.end()), 0);
}

TEST(PrismShape, VolumeLowestCornerAndHalfWidth) {
  const PrismShape prism{0.02, 0.1, 0.05};
  EXPECT_NEAR(prism.HalfWidthAt(-0.05), 0.02 + 0.05 * std::tan(0.05), 1e-15);
  const double volume =
      Simpson([&](double s) { return 4 * std::pow(prism.HalfWidthAt(s), 2); }, -0.05, 0.05);
  EXPECT_NEAR(prism.VolumeM3(), volume, 1e-12);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = Eigen::Vector3d(0, 0, 0.05);
  EXPECT_NEAR(prism.LowestZ(X_WO), 0, 1e-15);
  X_WO.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT(prism.LowestZ(X_WO), -0.001);  // a tilted prism stands on a corner
}

/// A pad at distance g from the prism's axis, facing the +y_O face, S's y along z_O.
Eigen::Isometry3d PadFacingPlusY(double g_m, double tilt_rad) {
  // S: x_S = x_O, y_S = z_O, z_S = −y_O (toward the object), the pad's centre at y = g.
  Eigen::Matrix3d R_OS;
  R_OS.col(0) = Eigen::Vector3d::UnitX();
  R_OS.col(1) = Eigen::Vector3d::UnitZ();
  R_OS.col(2) = -Eigen::Vector3d::UnitY();
  Eigen::Isometry3d X_OS = Eigen::Isometry3d::Identity();
  X_OS.linear() = Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitX()).toRotationMatrix() * R_OS;
  X_OS.translation() = Eigen::Vector3d(0, g_m, 0);
  return X_OS.inverse();
}

TEST(PrismFaceContact, VerticalPadTouchesAWedgeWhoseForceMatchesTheIntegral) {
  const PrismShape prism{0.02, 0.1, 0.05};
  const double k = 3e5, g = 0.0205, t = std::tan(prism.taper_rad);
  const PrismFaceContact c = FaceContactOnPad(prism, PadFacingPlusY(g, 0), 16, 16, 0.005, k);
  ASSERT_TRUE(c.in_contact);
  // pen(s) = w(s) − g over the face's width 2 w(s), from the pad's lower edge (s = −40 mm)
  // up to where w(s) = g.
  const double s_top = (prism.half_width_m - g) / t;
  const auto pressure_line = [&](double s) {
    const double w = prism.HalfWidthAt(s);
    return 2 * w * k * std::max(0.0, w - g);
  };
  const double force = Simpson(pressure_line, -0.04, s_top);
  EXPECT_NEAR(c.force_n, force, 1e-9 * force);
  const double moment = Simpson([&](double s) { return s * pressure_line(s); }, -0.04, s_top);
  const double y0 = 7.5 * 0.005;  // surface coordinates: S's y + the centre of taxel (0, 0)
  EXPECT_NEAR(c.centroid_m.y() - y0, moment / force, 1e-9);
  EXPECT_NEAR(c.centroid_m.x() - y0, 0, 1e-12);
  EXPECT_NEAR(c.max_penetration_m, prism.HalfWidthAt(-0.04) - g, 1e-12);
  EXPECT_NEAR(std::abs(c.orientation_rad), M_PI / 2, 1e-12);  // the axis runs along y_S
}

TEST(PrismFaceContact, PadTiltedByTheTaperPressesTheWholeFaceUniformly) {
  const PrismShape prism{0.02, 0.1, 0.05};
  const double k = 3e5, pen = 0.0003;
  // Tilted by θ about x_S the pad is parallel to the face; its centre, at the height of O,
  // sits pen inside the face along the normal, i.e. pen / cos θ closer to the axis.
  const double g = prism.half_width_m - pen / std::cos(prism.taper_rad);
  const PrismFaceContact c =
      FaceContactOnPad(prism, PadFacingPlusY(g, prism.taper_rad), 16, 16, 0.005, k);
  ASSERT_TRUE(c.in_contact);
  // Uniform pressure k·pen over the face's part on the array: the face is 100 mm long
  // along the pad's y, so the array's 80 mm clip it; its width 2 w(s) over that part.
  EXPECT_NEAR(c.max_penetration_m, pen, 1e-9);
  EXPECT_NEAR(c.force_n, k * pen * c.area_m2, 1e-9 * c.force_n);
  // The face point at pad coordinate u (along y_S) is at height s = cos θ·(u + (w0 − g)·sin θ).
  const double th = prism.taper_rad, shift = (prism.half_width_m - g) * std::sin(th);
  const double area = Simpson(
      [&](double u) { return 2 * prism.HalfWidthAt(std::cos(th) * (u + shift)); }, -0.04, 0.04);
  EXPECT_NEAR(c.area_m2, area, 1e-12);
}

TEST(PlantModel, PrismIsGraspedByItsFacesAndLifted) {
  PlantParams p;
  p.ideal = true;
  p.object = "prism";
  p.friction_coefficient = 0.8;
  PlantModel m(p);
  const double mass = p.object_density_kg_m3 * PrismShape{0.02, 0.1, 0.05}.VolumeM3();
  EXPECT_NEAR(m.mass_kg(), mass, 1e-12);
  for (int i = 0; i < 10000 && m.truth().contacts[0].normal_force_n < 1.0; ++i) {
    m.Step(kZero, kZero, -0.01);
  }
  const PlantContactTruth& left = m.truth().contacts[0];
  const PlantContactTruth& right = m.truth().contacts[1];
  ASSERT_TRUE(left.in_contact && right.in_contact);
  EXPECT_NEAR(left.normal_force_n, right.normal_force_n, 1e-9);
  EXPECT_NEAR(left.normal_force_n, m.face_contact(0).force_n, 1e-15);
  // The wider base touches first: the contact's centroid lies below the array's centre.
  EXPECT_LT(left.y_m, 7.5 * p.pitch_m - 0.005);
  for (int i = 0; i < 250; ++i) m.Step(Eigen::Vector3d(0, 0, 0.02), kZero, 0);
  EXPECT_EQ(m.truth().object_state, PlantObjectState::kHeld);
  EXPECT_GT(m.X_WO().translation().z(), 0.05 + 0.004);
}

TEST(PlantParams, PrismNeedsFlatPadsAndATaperThatLeavesBothEnds) {
  PlantParams p;
  p.object = "prism";
  p.fingertip = "cylinder";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "fingertip", "must be flat with object: prism");
  p.fingertip = "flat";
  p.prism_taper_rad = 0.5;  // tan 0.5 · 0.1 > 2 · 0.02
  EXPECT_CONFIG_ERROR(ValidateParams(p), "prism_taper_rad",
                      "with both end faces wider than 0 with object: prism");
  p.prism_taper_rad = -0.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "prism_taper_rad",
                      "with both end faces wider than 0 with object: prism");
  p.object_height_m = 0.01;  // tan 1.2 · 0.01 < 2 · 0.02, but the taper itself is too steep
  p.prism_taper_rad = 1.2;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "prism_taper_rad", "|prism_taper_rad| < 1 rad");
  p.object_height_m = 0.1;
  p.prism_taper_rad = 0.05;
  EXPECT_NO_THROW(ValidateParams(p));
  p.object = "cylinder";  // neither rule applies to other objects
  p.fingertip = "cylinder";
  p.prism_taper_rad = 0.5;
  EXPECT_NO_THROW(ValidateParams(p));
}

}  // namespace
}  // namespace vtp
