#include "stages/fusion/feature_pid.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace vtp {
namespace {

constexpr std::int64_t kStepNs = 4'000'000;  // 250 Hz
constexpr double kDt = 0.004;

FeaturePidParams Gains(double kp, double ki, double kd) {
  FeaturePidParams p;
  p.kp = Eigen::Vector4d::Constant(kp);
  p.ki = Eigen::Vector4d::Constant(ki);
  p.kd = Eigen::Vector4d::Constant(kd);
  return p;
}

TEST(WrapHalfOpen, MapsIntoHalfOpenInterval) {
  const double pi = std::numbers::pi;
  EXPECT_NEAR(WrapHalfOpen(0.3, pi), 0.3, 1e-12);
  EXPECT_NEAR(WrapHalfOpen(pi / 2, pi), pi / 2, 1e-12);   // the closed end stays
  EXPECT_NEAR(WrapHalfOpen(-pi / 2, pi), pi / 2, 1e-12);  // the open end maps over
  EXPECT_NEAR(WrapHalfOpen(pi - 0.1, pi), -0.1, 1e-12);   // a line's axis has no sign
  EXPECT_NEAR(WrapHalfOpen(-3 * pi + 0.2, pi), 0.2, 1e-12);
  EXPECT_EQ(WrapHalfOpen(5.0, 0), 5.0);  // not periodic
}

// The PID driving an integrator plant ẏ = −u (a servo that moves against the error)
// from y = 0 to the set point r = 1: P only gives the first-order response
// y(t) = 1 − exp(−kp·t); PI removes a constant disturbance's offset.
TEST(FeaturePid, StepResponseOfProportionalLoopIsFirstOrder) {
  FeaturePid pid(Gains(5.0, 0, 0));
  Eigen::Vector4d y = Eigen::Vector4d::Zero();
  const Eigen::Vector4d r = Eigen::Vector4d::Ones();
  const int steps = static_cast<int>(0.2 / kDt);  // t = 1/kp
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector4d u = pid.Update(y - r, y, k * kStepNs);
    y -= u * kDt;
  }
  // Forward Euler of ẏ = kp(r − y): y_n = 1 − (1 − kp·dt)^n.
  const double expected = 1 - std::pow(1 - 5.0 * kDt, steps);
  EXPECT_NEAR(y[0], expected, 1e-12);
  EXPECT_NEAR(y[0], 1 - std::exp(-1.0), 0.01);
}

TEST(FeaturePid, IntegralRemovesSteadyStateOffset) {
  FeaturePid p_only(Gains(5.0, 0, 0));
  FeaturePid pi(Gains(5.0, 10.0, 0));
  Eigen::Vector4d y1 = Eigen::Vector4d::Zero();
  Eigen::Vector4d y2 = Eigen::Vector4d::Zero();
  const Eigen::Vector4d r = Eigen::Vector4d::Ones();
  const double drift = 0.5;  // the plant drifts: ẏ = −u + drift
  for (int k = 0; k < 2500; ++k) {
    y1 += (-p_only.Update(y1 - r, y1, k * kStepNs) + Eigen::Vector4d::Constant(drift)) * kDt;
    y2 += (-pi.Update(y2 - r, y2, k * kStepNs) + Eigen::Vector4d::Constant(drift)) * kDt;
  }
  EXPECT_NEAR(y1[0] - 1, drift / 5.0, 1e-6);  // P: offset drift/kp
  EXPECT_NEAR(y2[0], 1.0, 1e-6);              // PI: none
  EXPECT_NEAR(pi.integral()[0], drift, 1e-6);
}

TEST(FeaturePid, IntegralStaysBoundedUnderSaturation) {
  FeaturePidParams p = Gains(1.0, 50.0, 0);
  p.integral_limit = Eigen::Vector4d::Constant(0.2);
  p.output_limit = Eigen::Vector4d::Constant(0.5);
  FeaturePid pid(p);
  const Eigen::Vector4d error = Eigen::Vector4d::Constant(3.0);  // a blocked actuator
  double max_integral = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector4d u = pid.Update(error, Eigen::Vector4d::Zero(), k * kStepNs);
    EXPECT_LE(std::abs(u[0]), 0.5 + 1e-12);
    max_integral = std::max(max_integral, std::abs(pid.integral()[0]));
  }
  EXPECT_LE(max_integral, 0.2 + 1e-12);  // 2000·50·3·0.004 = 1200 unclamped
  EXPECT_TRUE(pid.saturated()[0]);
  // On release the output leaves saturation as soon as the error reverses, not after
  // unwinding a huge integral: one step with error −1 gives u = −1 + I ≤ −0.8.
  const Eigen::Vector4d u =
      pid.Update(Eigen::Vector4d::Constant(-1.0), Eigen::Vector4d::Zero(), 2000 * kStepNs);
  EXPECT_LT(u[0], 0.0);

  // Without an output limit the clamp alone bounds the integral at exactly its limit.
  FeaturePidParams q = Gains(0.0, 50.0, 0);
  q.integral_limit = Eigen::Vector4d::Constant(0.2);
  FeaturePid clamped(q);
  for (int k = 0; k < 2000; ++k) clamped.Update(error, Eigen::Vector4d::Zero(), k * kStepNs);
  EXPECT_DOUBLE_EQ(clamped.integral()[0], 0.2);
  EXPECT_DOUBLE_EQ(clamped.output()[0], 0.2);
}

TEST(FeaturePid, NoDerivativeKickOnSetPointStep) {
  FeaturePid pid(Gains(2.0, 0, 10.0));
  const Eigen::Vector4d y = Eigen::Vector4d::Constant(0.3);
  Eigen::Vector4d r = Eigen::Vector4d::Zero();
  for (int k = 0; k < 10; ++k) pid.Update(y - r, y, k * kStepNs);
  r = Eigen::Vector4d::Constant(1.0);  // set-point step
  const Eigen::Vector4d u = pid.Update(y - r, y, 10 * kStepNs);
  EXPECT_NEAR(u[0], 2.0 * (0.3 - 1.0), 1e-12);  // kp·e only: kd sees no change of y
  EXPECT_EQ(pid.derivative()[0], 0.0);
}

TEST(FeaturePid, DerivativeActsOnMeasurementThroughFilter) {
  FeaturePidParams p = Gains(0, 0, 1.0);
  p.derivative_filter_s = 0.012;  // 3 samples
  FeaturePid pid(p);
  double y = 0;
  for (int k = 0; k < 200; ++k) {
    y = 0.01 * k * kDt;  // ramp at 0.01 per s
    pid.Update(Eigen::Vector4d::Constant(y), Eigen::Vector4d::Constant(y), k * kStepNs);
  }
  EXPECT_NEAR(pid.derivative()[0], 0.01, 1e-9);  // the filter settles on the slope
  // A step of the measurement is spread over the filter time: first sample a = 1/4.
  FeaturePid fresh(p);
  fresh.Update(Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero(), 0);
  fresh.Update(Eigen::Vector4d::Zero(), Eigen::Vector4d::Constant(0.004), kStepNs);
  EXPECT_NEAR(fresh.derivative()[0], 0.25 * 1.0, 1e-12);
}

TEST(FeaturePid, WrappedChannelSeesNoJumpAcrossTheAxisEnd) {
  FeaturePidParams p = Gains(0, 0, 1.0);
  p.measurement_period[3] = std::numbers::pi;
  FeaturePid pid(p);
  const double pi = std::numbers::pi;
  pid.Update(Eigen::Vector4d::Zero(), Eigen::Vector4d(0, 0, 0, pi / 2 - 0.001), 0);
  pid.Update(Eigen::Vector4d::Zero(), Eigen::Vector4d(0, 0, 0, -pi / 2 + 0.001), kStepNs);
  EXPECT_NEAR(pid.derivative()[3], 0.002 / kDt, 1e-9);  // +0.002 rad, not −π
}

TEST(FeaturePid, StampsDriveDtAndStaleOrGapSamples) {
  FeaturePid pid(Gains(0, 1.0, 0));
  const Eigen::Vector4d e = Eigen::Vector4d::Ones();
  pid.Update(e, e, 1'000'000'000);
  pid.Update(e, e, 1'010'000'000);  // 10 ms later
  EXPECT_NEAR(pid.integral()[0], 0.01, 1e-12);
  const Eigen::Vector4d held = pid.output();
  const Eigen::Vector4d again = pid.Update(e * 5, e, 1'010'000'000);  // duplicate stamp
  EXPECT_TRUE(pid.stale_sample());
  EXPECT_EQ(again, held);
  pid.Update(e, e, 2'000'000'000);  // 1 s gap > max_dt_s: restart
  EXPECT_EQ(pid.integral()[0], 0.0);
  pid.Reset();
  EXPECT_EQ(pid.output()[0], 0.0);
}

}  // namespace
}  // namespace vtp
