// The sweep's measurements (tactile_sweep.h): static cases and slip trials.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "stages/sim/random.h"
#include "stages/tactile/axis_angle.h"
#include "stages/tactile/shear_slip.h"
#include "tests/testing/tactile_sweep.h"
#include "tests/testing/tactile_sweep_chain.h"

namespace vtp::sweep {
namespace {

constexpr int kSide = 16;
constexpr double kLastCentreM = (kSide - 1) * kPitch;  // taxel centres from 0 to this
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
  s.slip_noise_test = grid.slip_noise_test;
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
          const TactileSimParams p = SizedFor(SensorParams(c, seed), size_m, force_n);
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

/// The last frames of a hold, printed at a false start (Grid::trace_holds): the
/// centroid's path and which taxels crossed the break threshold.
class HoldTrace {
 public:
  static constexpr int kFrames = 70;
  void Add(const Chain& chain, const ContactSet& set) {
    Entry& e = ring_[static_cast<std::size_t>(n_ % kFrames)];
    ++n_;
    e.count = set.count;
    e.x_m = set.count > 0 ? set.contacts[0].x_m : 0;
    e.y_m = set.count > 0 ? set.contacts[0].y_m : 0;
    e.force_n = set.count > 0 ? set.contacts[0].force_n : 0;
    const double brk = chain.features().break_threshold_pa();
    const auto& v = chain.pressure().values;
    for (std::size_t i = 0; i < e.above.size(); ++i) {
      e.above[i] = i < static_cast<std::size_t>(chain.pressure().size()) && v[i] > brk;
      e.pa[i] = i < static_cast<std::size_t>(chain.pressure().size()) ? v[i] : 0;
    }
  }
  void Print(std::int64_t seed, double t_s, const Chain& chain) const {
    if (n_ < kFrames) return;
    const Entry& now = At(0);
    std::printf("    trace sensor %lld t %.4f s: contacts %d, force %.3f N, break %.1f Pa\n",
                static_cast<long long>(seed), t_s, now.count, now.force_n,
                chain.features().break_threshold_pa());
    for (const int back : {1, 2, 4, 8, 16, 32, 64}) {
      const Entry& e = At(back);
      std::printf("      %2d frames back: centroid moved %+7.2f, %+7.2f um\n", back,
                  1e6 * (now.x_m - e.x_m), 1e6 * (now.y_m - e.y_m));
    }
    for (int back = 0; back < 64; ++back) {  // crossings, newest first
      const Entry& a = At(back);
      const Entry& b = At(back + 1);
      for (std::size_t i = 0; i < a.above.size(); ++i) {
        if (a.above[i] == b.above[i]) continue;
        std::printf(
            "      %2d back: taxel (%zu, %zu) %s (%.1f -> %.1f Pa), centroid step %+.2f, "
            "%+.2f um\n",
            back, i / 16, i % 16, a.above[i] ? "joins" : "leaves", b.pa[i], a.pa[i],
            1e6 * (a.x_m - b.x_m), 1e6 * (a.y_m - b.y_m));
      }
    }
  }

 private:
  struct Entry {
    int count = 0;
    double x_m = 0, y_m = 0, force_n = 0;
    std::array<bool, 256> above{};
    std::array<float, 256> pa{};
  };
  const Entry& At(int back) const {
    return ring_[static_cast<std::size_t>((n_ - 1 - back + 10 * kFrames) % kFrames)];
  }
  std::vector<Entry> ring_ = std::vector<Entry>(kFrames);
  long n_ = 0;
};

/// Where and when a slip trial (or hold) starts: all the random draws of one trial.
struct TrialPlacement {
  double x0 = 0, y0 = 0, direction = 0, onset = 0, t0 = 0;
};

TrialPlacement DrawPlacement(Random& r) {
  TrialPlacement a;
  Place(0, r, a.x0, a.y0);
  a.x0 = 0.5 * kLastCentreM + 0.5 * (a.x0 - 0.5 * kLastCentreM);  // within ±10 mm of the middle
  a.y0 = 0.5 * kLastCentreM + 0.5 * (a.y0 - 0.5 * kLastCentreM);
  a.direction = 2 * std::numbers::pi * r.Uniform();
  a.onset = kOnsetS + 0.001 * r.Uniform();  // at any phase of the frame clock
  // Not later: the default drift (0.5 counts/s, random sign) takes a taxel from its
  // offset (100 ± 10 counts) to the ADC's 0 rail in about 200 s.
  a.t0 = 5 + 55 * r.Uniform();
  return a;
}

/// One frame of a slip trial as SlipFollow needs it.
struct FollowFrame {
  double t_s = 0;
  bool contact = false;
  double x_m = 0, y_m = 0, measure = 0;
};

/// The SlipFollow of a slide at `speed_m_s` along `direction` from `onset_s` (see its
/// comment), from the trial's frames.
SlipFollow FollowOf(const std::vector<FollowFrame>& frames, double onset_s, double direction,
                    double speed_m_s) {
  SlipFollow f;
  std::size_t first = 0;
  while (first < frames.size() && frames[first].t_s < onset_s) ++first;
  if (first < static_cast<std::size_t>(SlipFollow::kLongFrames)) return f;
  const auto along = [&](const FollowFrame& e) {
    return e.x_m * std::cos(direction) + e.y_m * std::sin(direction);
  };
  double stick = 0, dd_x = 0, dd_y = 0;
  int n_stick = 0, n_dd = 0;
  for (std::size_t i = first - SlipFollow::kLongFrames; i < first; ++i) {
    if (!frames[i].contact) return f;
    stick += along(frames[i]);
    ++n_stick;
    if (i < first - SlipFollow::kLongFrames + 2) continue;
    const double ddx = frames[i].x_m - 2 * frames[i - 1].x_m + frames[i - 2].x_m;
    const double ddy = frames[i].y_m - 2 * frames[i - 1].y_m + frames[i - 2].y_m;
    dd_x += ddx * ddx;
    dd_y += ddy * ddy;
    ++n_dd;
  }
  stick /= n_stick;
  f.noise_m = 0.5 * (std::sqrt(dd_x / (6 * n_dd)) + std::sqrt(dd_y / (6 * n_dd)));
  const auto gain = [&](int n) {
    double num = 0, den = 0;
    for (std::size_t i = first; i < first + static_cast<std::size_t>(n); ++i) {
      if (i >= frames.size() || !frames[i].contact) return std::nan("");
      const double h = frames[i].t_s - onset_s;
      num += (along(frames[i]) - stick) * h;
      den += h * h;
    }
    return num / den / speed_m_s;
  };
  f.gain_first = gain(SlipFollow::kFirstFrames);
  f.gain_long = gain(SlipFollow::kLongFrames);
  for (int k = 0; k < SlipFollow::kMeasureFrames; ++k) {
    const std::size_t i = first + static_cast<std::size_t>(k);
    if (i < frames.size()) f.measure[static_cast<std::size_t>(k)] = frames[i].measure;
  }
  return f;
}

/// One slip trial (speed 0: the static hold of `duration_s`) at `at`; adds to `out`.
void SlipTrial(const Condition& c, const CalibrationData& cal, std::int64_t seed,
               const TrialPlacement& at, double speed_m_s, bool ramp, double duration_s, int tag,
               const Grid& grid, Samples& out) {
  const TactileSimParams p = [&] {
    TactileSimParams q = SensorParams(c, seed);
    q.peak_force_n = kSlipForceN;
    q.contact_radius_m = kSlipRadiusM;
    return q;
  }();
  const double x0 = at.x0, y0 = at.y0, direction = at.direction, onset = at.onset, t0 = at.t0;
  const double end = speed_m_s > 0 ? onset + kSlideS : duration_s;
  const double until = speed_m_s > 0 ? end + kAfterS : duration_s;
  Chain chain(p, cal, false, grid.centroid_above_break, grid.centroid_above_make);
  chain.Prime(t0);
  if (speed_m_s == 0) {
    out.hold_false_each.push_back(0);
    out.hold_peak_each.push_back(0);
  }
  ShearSlipTracker tracker(SlipParams(grid));
  HoldTrace trace;
  double first = std::nan("");
  int false_starts = 0;
  const auto frames = static_cast<std::int64_t>(until * kRateHz);
  std::vector<FollowFrame> follow;
  if (speed_m_s > 0) follow.reserve(static_cast<std::size_t>(frames));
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
    if (speed_m_s == 0) {
      for (int j = 0; j < tracked.count; ++j) {
        const double m = tracker.start_measure(tracked.contacts[static_cast<std::size_t>(j)].id);
        out.hold_peak_measure = std::max(out.hold_peak_measure, m);
        out.hold_peak_each.back() = std::max(out.hold_peak_each.back(), m);
      }
    }
    if (speed_m_s > 0) {
      FollowFrame e;
      e.t_s = t;
      e.contact = tracked.count > 0;
      if (e.contact) {
        const auto& c0 = tracked.contacts[0];
        e.x_m = c0.x_m;
        e.y_m = c0.y_m;
        e.measure = tracker.start_measure(c0.id);
      }
      follow.push_back(e);
    }
    if (grid.trace_holds && speed_m_s == 0) trace.Add(chain, set);
    for (const TactileEvent& e : events.view()) {
      if (e.kind != TactileEvent::Kind::kSlipStarted) continue;
      if (speed_m_s == 0) {
        if (grid.trace_holds) trace.Print(seed, t, chain);
        ++out.hold_false_slips;
        ++out.hold_false_each.back();
        out.hold_false_at_s.push_back(t);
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
  out.slip_follow.push_back(FollowOf(follow, onset, direction, speed_m_s));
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
      const TrialPlacement at = DrawPlacement(r);  // drawn even if skipped: the hold's stays
      const int tag = static_cast<int>(i) * 10 + (ramp ? 1 : 0);
      if (grid.slip_trials && (grid.only_slip_tag < 0 || grid.only_slip_tag == tag)) {
        SlipTrial(c, cal, seed, at, grid.slip_speeds_m_s[i], ramp, 0, tag, grid, out);
      }
    }
  }
  if (!(grid.hold_s > 0)) return out;
  for (int placement = grid.hold_first_placement; placement < grid.hold_placements; ++placement) {
    // Placement 0: after the slip trials' draws (the sweep's hold); 1: the same stream
    // from its start (the hold run alone: the earlier probe's); k >= 2: a stream of its own.
    Random alone(static_cast<std::uint64_t>(seed) * 104729 + 3 +
                 (placement >= 2 ? 1000003ULL * static_cast<std::uint64_t>(placement) : 0));
    const TrialPlacement at = DrawPlacement(placement == 0 ? r : alone);
    SlipTrial(c, cal, seed, at, 0, false, grid.hold_s, -1, grid, out);
  }
  return out;
}

}  // namespace vtp::sweep
