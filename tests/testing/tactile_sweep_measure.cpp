// The sweep's measurements (tactile_sweep.h): static cases and slip trials.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "stages/sim/random.h"
#include "stages/tactile/axis_angle.h"
#include "stages/tactile/shear_slip.h"
#include "tests/testing/tactile_sweep.h"
#include "tests/testing/tactile_sweep_chain.h"

namespace vtp::sweep {
namespace {

constexpr int kSide = 16;
constexpr double kLastCentreM = (kSide - 1) * kPitch;  // taxel centres from 0 to this
constexpr double kLineLengthM = 0.030;                 // 6 taxels: orientation is measured
constexpr double kRampOnsetS = 0.020;                  // a ramp onset reaches speed in this
constexpr double kSlideS = 0.3, kAfterS = 0.2, kOnsetS = 0.3, kPressRampS = 0.1;
constexpr double kSlipForceN = 1.2, kSlipRadiusM = 0.004;
constexpr double kMatchSlackS = 0.02;  // a start up to this after a true slip ends is its

std::int64_t Ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

/// Where case `position` puts a contact: 0 interior, 1 at an edge, 2 at a corner.
void Place(int position, Random& r, double& x_m, double& y_m) {
  const double mid = 0.5 * kLastCentreM;
  x_m = mid + (r.Uniform() - 0.5) * 0.04;
  y_m = mid + (r.Uniform() - 0.5) * 0.04;
  if (position >= 1) x_m = kLastCentreM - r.Uniform() * kPitch;
  if (position >= 2) y_m = r.Uniform() * kPitch;
}

ShearSlipParams SlipParams(const Grid& grid) {
  ShearSlipParams s;  // as tactile_accuracy_test.cpp
  s.touch_force_n = 0.5;
  s.over_force_n = 1.8;
  s.slip_noise_k = grid.slip_noise_k;
  s.slip_min_speed_m_s = grid.slip_min_speed_m_s;
  return s;
}

}  // namespace

Samples MeasureStatic(const Condition& c, const CalibrationData& cal, std::int64_t seed,
                      const Grid& grid) {
  Samples out;
  Random r(static_cast<std::uint64_t>(seed) * 7919 + 17);
  const IndenterShape shapes[] = {IndenterShape::kSphere, IndenterShape::kLine,
                                  IndenterShape::kPunch};
  for (int shape_index = 0; shape_index < 3; ++shape_index) {
    const IndenterShape shape = shapes[shape_index];
    for (std::size_t size_index = 0; size_index < grid.sizes_m.size(); ++size_index) {
      const double size_m = grid.sizes_m[size_index];
      for (std::size_t force_index = 0; force_index < grid.forces_n.size(); ++force_index) {
        const double force_n = grid.forces_n[force_index];
        for (int position = 0; position < grid.positions; ++position) {
          const int tag = shape_index * 1000 + static_cast<int>(size_index) * 100 +
                          static_cast<int>(force_index) * 10 + position;
          TactileSimParams p = SensorParams(c, seed);
          p.peak_force_n = force_n;  // sizes hold at the case's force
          p.contact_radius_m = 0.5 * size_m;
          p.line_half_width_m = 0.5 * size_m;
          p.line_length_m = kLineLengthM;
          p.punch_radius_m = 0.5 * size_m;
          IndenterContact contact;
          contact.shape = shape;
          contact.force_n = force_n;
          Place(position, r, contact.x_m, contact.y_m);
          contact.orientation_rad = (r.Uniform() - 0.5) * std::numbers::pi;
          // Not later: the default drift (0.5 counts/s, random sign) takes a taxel from its
          // offset (100 ± 10 counts) to the ADC's 0 rail in about 200 s.
          const double t0 = 5 + 55 * r.Uniform();
          const bool line = shape == IndenterShape::kLine;
          Chain chain(p, cal, line);
          chain.Prime(t0);
          const std::size_t first_sample = out.centroid_pitch.size();
          const std::size_t first_orientation = out.orientation_deg.size();
          const int first_frames = out.frames, first_missed = out.missed;
          bool checked = false, in_range = true, whole_line = false;
          for (int k = 0; k < grid.frames + 10 && in_range; ++k) {
            ContactSet set;
            chain.Step(t0 + k / kRateHz, std::span<const IndenterContact>(&contact, 1), set);
            if (!checked) {
              checked = true;
              const auto forces = chain.model().TaxelForces();
              const double peak = *std::max_element(forces.begin(), forces.end());
              in_range = peak / (kPitch * kPitch) <= grid.calibrated_max_pa;
              whole_line = line && chain.truth().count == 1 &&
                           chain.truth().contacts[0].force_n > 0.999 * force_n;
            }
            if (k < 10) continue;  // the step load's first frames (features' window)
            const ContactTruth& truth = chain.truth();
            if (truth.count != 1) continue;
            const auto& t = truth.contacts[0];
            ++out.frames;
            const ContactSet::Contact* d = Nearest(set, t.x_m, t.y_m);
            if (d == nullptr) {
              ++out.missed;
              continue;
            }
            out.centroid_pitch.push_back(std::hypot(d->x_m - t.x_m, d->y_m - t.y_m) / kPitch);
            out.force_percent.push_back(100 * std::fabs(d->force_n - t.force_n) / t.force_n);
            out.static_tag.push_back(tag);
            if (whole_line) {
              out.orientation_tag.push_back(tag);
              out.orientation_deg.push_back(AxisDistance(d->orientation_rad, t.orientation_rad) /
                                            kDeg);
            }
          }
          if (!in_range) {  // measured frames of an out-of-range case are dropped
            out.centroid_pitch.resize(first_sample);
            out.force_percent.resize(first_sample);
            out.static_tag.resize(first_sample);
            out.orientation_deg.resize(first_orientation);
            out.orientation_tag.resize(first_orientation);
            out.frames = first_frames;
            out.missed = first_missed;
            ++out.out_of_range;
            continue;
          }
          ++out.cases;
        }
      }
    }
  }
  return out;
}

namespace {

/// One slip trial (speed 0: the static hold of `duration_s`); adds to `out`.
void SlipTrial(const Condition& c, const CalibrationData& cal, std::int64_t seed, Random& r,
               double speed_m_s, bool ramp, double duration_s, int tag, const Grid& grid,
               Samples& out) {
  const TactileSimParams p = [&] {
    TactileSimParams q = SensorParams(c, seed);
    q.peak_force_n = kSlipForceN;
    q.contact_radius_m = kSlipRadiusM;
    return q;
  }();
  double x0 = 0, y0 = 0;
  Place(0, r, x0, y0);
  x0 = 0.5 * kLastCentreM + 0.5 * (x0 - 0.5 * kLastCentreM);  // within ±10 mm of the middle
  y0 = 0.5 * kLastCentreM + 0.5 * (y0 - 0.5 * kLastCentreM);
  const double direction = 2 * std::numbers::pi * r.Uniform();
  const double onset = kOnsetS + 0.001 * r.Uniform();  // at any phase of the frame clock
  // Not later: the default drift (0.5 counts/s, random sign) takes a taxel from its
  // offset (100 ± 10 counts) to the ADC's 0 rail in about 200 s.
  const double t0 = 5 + 55 * r.Uniform();
  const double end = speed_m_s > 0 ? onset + kSlideS : duration_s;
  const double until = speed_m_s > 0 ? end + kAfterS : duration_s;
  Chain chain(p, cal, false, grid.centroid_above_break);
  chain.Prime(t0);
  ShearSlipTracker tracker(SlipParams(grid));
  double first = std::nan("");
  int false_starts = 0;
  const auto frames = static_cast<std::int64_t>(until * kRateHz);
  for (std::int64_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / kRateHz;
    // Distance travelled since the onset: a step to speed, or a ramp over kRampOnsetS.
    const double moving = std::clamp(t, onset, end) - onset;
    const double ramp_s = ramp ? kRampOnsetS : 0.0;
    const double travelled = moving < ramp_s ? 0.5 * speed_m_s * moving * moving / ramp_s
                                             : speed_m_s * (moving - 0.5 * ramp_s);
    IndenterContact contact;
    contact.shape = IndenterShape::kSphere;
    contact.force_n = kSlipForceN * std::min(1.0, t / kPressRampS);
    contact.x_m = x0 + travelled * std::cos(direction);
    contact.y_m = y0 + travelled * std::sin(direction);
    contact.slipping = speed_m_s > 0 && t >= onset && t < end;
    ContactSet set, tracked;
    if (!(contact.force_n > 0)) {
      chain.Step(t0 + t, {}, set);
    } else {
      chain.Step(t0 + t, std::span<const IndenterContact>(&contact, 1), set);
    }
    ShearSlipEventBuffer events;
    tracker.Update(set, Ns(t0 + t), tracked, events);
    for (const TactileEvent& e : events.view()) {
      if (e.kind != TactileEvent::Kind::kSlipStarted) continue;
      if (speed_m_s == 0) {
        ++out.hold_false_slips;
        continue;
      }
      ++out.reported;
      if (t >= onset && t <= end + kMatchSlackS) {
        ++out.correct;
        if (std::isnan(first)) first = t;
      } else {
        ++false_starts;
      }
    }
  }
  if (speed_m_s == 0) {
    out.hold_s += duration_s;
    return;
  }
  const bool slow = speed_m_s < 0.005 - 1e-12;
  out.slip_tag.push_back(tag);
  out.slip_latency_ms.push_back(1e3 * (first - onset));
  out.slip_false.push_back(false_starts);
  ++out.true_slips;
  if (slow) ++out.slow_true_slips;
  if (!std::isnan(first)) {
    ++out.recalled;
    if (slow) ++out.slow_recalled;
    (slow ? out.latency_slow_ms : out.latency_ms).push_back(1e3 * (first - onset));
  }
}

}  // namespace

Samples MeasureSlip(const Condition& c, const CalibrationData& cal, std::int64_t seed,
                    const Grid& grid) {
  Samples out;
  Random r(static_cast<std::uint64_t>(seed) * 104729 + 3);
  for (std::size_t i = 0; i < grid.slip_speeds_m_s.size(); ++i) {
    for (const bool ramp : {false, true}) {
      if (ramp && !grid.ramp_onsets) continue;
      SlipTrial(c, cal, seed, r, grid.slip_speeds_m_s[i], ramp, 0,
                static_cast<int>(i) * 10 + (ramp ? 1 : 0), grid, out);
    }
  }
  if (grid.hold_s > 0) SlipTrial(c, cal, seed, r, 0, false, grid.hold_s, -1, grid, out);
  return out;
}

}  // namespace vtp::sweep
