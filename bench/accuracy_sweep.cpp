/// accuracy_sweep: the full tactile accuracy sweep (tests/testing/tactile_sweep.h) under
/// each condition — oracle, fitted, mismatch (lab preset, fitted), mismatch+table — over
/// `--seeds` sensors (default 10): static spheres, lines (30 mm, orientation) and flat
/// punches of 2, 4, 8, 15 mm at 0.1, 0.3, 1, 2, 5 N at interior, edge and corner
/// positions (10 frames each); slips at 2, 5, 10, 20, 50 mm/s with step and ramp onsets;
/// a 60 s static hold for false slips (`--hold-seeds`, default all). Prints median, p95
/// and worst per condition, the goal lines (p95, mismatch + fitted), and which single
/// non-ideality bounds the force figure (`--by-effect`: the lab preset with all effects but
/// one off, over `--effect-seeds` sensors). docs/accuracy.md holds its output.
/// The conditions: the four above, then mismatch+kernel and mismatch+table+kernel (the
/// crosstalk fitted as a kernel, `vtpipe calibrate --crosstalk-kernel 3`), then
/// mismatch+monotone and mismatch+monotone+kernel (the fit's response a monotone curve,
/// `--response-shape monotone`); `--only a,b` runs those named alone (the goal lines need
/// "mismatch"). `--effect-kernel` runs the by-effect lines calibrated with the kernel too,
/// `--effect-monotone` with the monotone response and the kernel, `--effect-no-ratio`
/// without the 4-neighbour lines, `--effects a,b` only those effects, `--effect-lines
/// only|without` only those lines, `--effect-groups` also the whole lab preset, and it
/// without the history effects and without the memoryless ones (MemorylessEffectNames,
/// HistoryEffectNames; LabWithoutThese; `--effects none` for these alone). With `--slips-only` each
/// line also prints its 5 mm/s step per sensor: latency, the centroid's noise and its gain over the
/// first 10 and 64 frames (SlipFollow).
///   build/bench/accuracy_sweep [--seeds N] [--hold-seeds N] [--by-effect] [--effect-seeds N]
///                              [--only names] [--effect-kernel] [--effect-monotone]
///                              [--effect-no-ratio] [--effects names]
///                              [--effect-lines only|without] [--effect-groups]
///                              [--slip-noise-k K] [--slip-min-speed M] [--slips-only]
///                              [--centroid-above-break]
///                              [--hold-placements N] [--hold-from P] [--holds-only]
///                              [--trace-holds] [--seed-from S] [--centroid-above-make]
///                              [--slip-noise-test windows|onset]
/// `--slip-noise-k K`: ShearSlip judges slip against the centroid's own noise
/// (slip_noise_k, SlipSignificance) instead of the paper's dr, no slope below M m/s being
/// slip (slip_min_speed_m_s), with `--slip-noise-test onset` the onset-aware fit
/// (slip_noise_test) instead of the 8..64-frame windows; `--centroid-above-break`: the
/// slip trials' centroids weighted by the pressure above the break threshold
/// (`--centroid-above-make`: above the make threshold, ContactFeatures'
/// centroid_above_make); `--slips-only`: no static
/// cases (with `--by-effect` too, which then prints each line's slips per speed).
/// `--hold-placements N`: N holds per sensor, each at another position and start
/// time (placement 0 the sweep's, after its slip trials; 1 the hold alone; more seeded
/// apart), from placement `--hold-from P` (default 0); `--holds-only`: no slip trials;
/// `--trace-holds`: at each false start in a hold, the centroid's path and the taxels
/// that crossed the break threshold over the last 64 frames.
/// Each hold's peak slip measure against its limit is printed with its false slips (a
/// SLIP starts above 1; at k' < k the measure is at most k / k' of it).
/// Defaults: one hold, the sweep's.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/testing/tactile_sweep.h"

namespace {

using vtp::sweep::Quantile;
using vtp::sweep::Samples;

void Row(const char* condition, const char* quantity, const std::vector<double>& v,
         const char* unit) {
  std::printf("  %-15s %-22s n=%-6zu median %8.4f  p95 %8.4f  worst %8.4f %s\n", condition,
              quantity, v.size(), Quantile(v, 0.5), Quantile(v, 0.95), Quantile(v, 1.0), unit);
}

void Print(const std::string& name, const Samples& s) {
  const char* c = name.c_str();
  Row(c, "centroid", s.centroid_pitch, "pitch");
  Row(c, "force", s.force_percent, "%");
  Row(c, "orientation (lines)", s.orientation_deg, "deg");
  Row(c, "slip latency >=5mm/s", s.latency_ms, "ms");
  Row(c, "slip latency <5mm/s", s.latency_slow_ms, "ms");
  std::printf(
      "  %-15s static: %d cases in range, %d beyond the calibrated range; %d frames, %d "
      "missed\n",
      c, s.cases, s.out_of_range, s.frames, s.missed);
  const int fast_true = s.true_slips - s.slow_true_slips;
  const int fast_recalled = s.recalled - s.slow_recalled;
  std::printf(
      "  %-15s slip: recall %d/%d (>=5mm/s %d/%d, <5mm/s %d/%d), precision %d/%d, false "
      "slips %d in %.0f s of hold (peak measure / limit %.3f)\n",
      c, s.recalled, s.true_slips, fast_recalled, fast_true, s.slow_recalled, s.slow_true_slips,
      s.correct, s.reported, s.hold_false_slips, s.hold_s, s.hold_peak_measure);
}

/// p95 of centroid and force per shape × size, and per force, from the tags.
void Breakdown(const Samples& s, const vtp::sweep::Grid& grid) {
  const char* shapes[] = {"sphere", "line", "punch"};
  std::printf("  p95 per shape and size (centroid pitch / force %%):\n");
  for (int shape = 0; shape < 3; ++shape) {
    std::printf("    %-7s", shapes[shape]);
    for (std::size_t size = 0; size < grid.sizes_m.size(); ++size) {
      std::vector<double> c, f;
      for (std::size_t i = 0; i < s.static_tag.size(); ++i) {
        const int t = s.static_tag[i];
        if (t / 1000 != shape || (t / 100) % 10 != static_cast<int>(size)) continue;
        c.push_back(s.centroid_pitch[i]);
        f.push_back(s.force_percent[i]);
      }
      std::printf("  %2.0f mm %6.3f / %6.2f", grid.sizes_m[size] * 1e3, Quantile(c, 0.95),
                  Quantile(f, 0.95));
    }
    std::printf("\n");
  }
  std::printf("  p95 per force (centroid pitch / force %%):");
  for (std::size_t force = 0; force < grid.forces_n.size(); ++force) {
    std::vector<double> c, f;
    for (std::size_t i = 0; i < s.static_tag.size(); ++i) {
      if ((s.static_tag[i] / 10) % 10 != static_cast<int>(force)) continue;
      c.push_back(s.centroid_pitch[i]);
      f.push_back(s.force_percent[i]);
    }
    std::printf("  %.1f N %.3f / %.2f", grid.forces_n[force], Quantile(c, 0.95), Quantile(f, 0.95));
  }
  std::printf("\n  p95 per position (interior, edge, corner):");
  for (int position = 0; position < grid.positions; ++position) {
    std::vector<double> c, f;
    for (std::size_t i = 0; i < s.static_tag.size(); ++i) {
      if (s.static_tag[i] % 10 != position) continue;
      c.push_back(s.centroid_pitch[i]);
      f.push_back(s.force_percent[i]);
    }
    std::printf("  %.3f / %.2f", Quantile(c, 0.95), Quantile(f, 0.95));
  }
  std::printf("\n  orientation p95 per line width (deg):");
  for (std::size_t size = 0; size < grid.sizes_m.size(); ++size) {
    std::vector<double> o;
    for (std::size_t i = 0; i < s.orientation_tag.size(); ++i) {
      if ((s.orientation_tag[i] / 100) % 10 == static_cast<int>(size))
        o.push_back(s.orientation_deg[i]);
    }
    std::printf("  %.0f mm %.2f (n=%zu)", grid.sizes_m[size] * 1e3, Quantile(o, 0.95), o.size());
  }
  std::printf(
      "\n  slip per speed (step | ramp): detected/trials, latency median/worst ms, false starts\n");
  for (std::size_t speed = 0; speed < grid.slip_speeds_m_s.size(); ++speed) {
    std::printf("    %4.0f mm/s", grid.slip_speeds_m_s[speed] * 1e3);
    for (int ramp = 0; ramp < 2; ++ramp) {
      std::vector<double> l;
      int trials = 0, falses = 0;
      for (std::size_t i = 0; i < s.slip_tag.size(); ++i) {
        if (s.slip_tag[i] != static_cast<int>(speed) * 10 + ramp) continue;
        ++trials;
        falses += s.slip_false[i];
        if (!std::isnan(s.slip_latency_ms[i])) l.push_back(s.slip_latency_ms[i]);
      }
      std::printf("  | %2zu/%-2d %6.2f/%6.2f false %d", l.size(), trials, Quantile(l, 0.5),
                  Quantile(l, 1.0), falses);
    }
    std::printf("\n");
  }
}

/// One figure per sensor (seeds 1..), with its median and worst (largest).
void PerSensor(const char* what, const std::vector<double>& v) {
  std::printf("    %-26s", what);
  for (const double x : v) std::printf(" %.2f", x);
  std::printf(" | median %.3f, largest %.3f\n", Quantile(v, 0.5), Quantile(v, 1.0));
}

const char* Met(bool ok) { return ok ? "met" : "NOT met"; }

/// The static entries of `s` whose tag passes `keep`.
Samples Subset(const Samples& s, bool (*keep)(int tag)) {
  Samples out = s;
  out.centroid_pitch.clear();
  out.force_percent.clear();
  out.orientation_deg.clear();
  for (std::size_t i = 0; i < s.static_tag.size(); ++i) {
    if (!keep(s.static_tag[i])) continue;
    out.centroid_pitch.push_back(s.centroid_pitch[i]);
    out.force_percent.push_back(s.force_percent[i]);
  }
  for (std::size_t i = 0; i < s.orientation_tag.size(); ++i) {
    if (keep(s.orientation_tag[i])) out.orientation_deg.push_back(s.orientation_deg[i]);
  }
  return out;
}

/// Contacts 15 mm across (3 taxels: sizes index 3), away from the edges.
bool Resolved(int tag) { return (tag / 100) % 10 == 3 && tag % 10 == 0; }

void StaticGoals(const char* what, const Samples& s) {
  const double c95 = Quantile(s.centroid_pitch, 0.95), f95 = Quantile(s.force_percent, 0.95);
  const double o95 = Quantile(s.orientation_deg, 0.95);
  std::printf("goal centroid p95 <= 0.05 pitch (%s): %.4f -> %s\n", what, c95, Met(c95 <= 0.05));
  std::printf("goal force p95 <= 2 %% (%s): %.3f %% -> %s\n", what, f95, Met(f95 <= 2));
  std::printf("goal orientation p95 <= 2 deg (%s, lines >= 6 taxels): %.3f -> %s\n", what, o95,
              Met(o95 <= 2));
}

void Goals(const Samples& s) {
  const double l95 = Quantile(s.latency_ms, 0.95);
  const int fast_true = s.true_slips - s.slow_true_slips;
  const double recall_fast = fast_true > 0 ? double(s.recalled - s.slow_recalled) / fast_true : 0;
  const double recall = s.true_slips > 0 ? double(s.recalled) / s.true_slips : 0;
  const double precision = s.reported > 0 ? double(s.correct) / s.reported : 1;
  StaticGoals("whole sweep", s);
  StaticGoals("15 mm contacts, interior", Subset(s, Resolved));
  std::printf("goal slip latency p95 <= 5 ms (>= 5 mm/s): %.2f ms (%zu of %d detected) -> %s\n",
              l95, s.latency_ms.size(), fast_true,
              Met(l95 <= 5 && static_cast<int>(s.latency_ms.size()) == fast_true));
  std::printf("goal slip recall >= 0.99: %.3f (>= 5 mm/s: %.3f) -> %s\n", recall, recall_fast,
              Met(recall >= 0.99));
  std::printf("goal slip precision >= 0.99: %.3f -> %s\n", precision, Met(precision >= 0.99));
  std::printf("goal 0 false slips in a 60 s hold: %d in %.0f s -> %s\n", s.hold_false_slips,
              s.hold_s, Met(s.hold_false_slips == 0));
}

int Arg(int argc, char** argv, const std::string& name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (argv[i] == name) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

std::string Text(int argc, char** argv, const std::string& name) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (argv[i] == name) return argv[i + 1];
  }
  return "";
}

/// `name` is in the comma-separated `list` (an empty list holds every name).
bool Listed(const std::string& list, const std::string& name) {
  if (list.empty()) return true;
  return ("," + list + ",").find("," + name + ",") != std::string::npos;
}

bool Flag(int argc, char** argv, const std::string& name) {
  for (int i = 1; i < argc; ++i) {
    if (argv[i] == name) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vtp::sweep;
  const int seeds = Arg(argc, argv, "--seeds", 10);
  const int hold_seeds = Arg(argc, argv, "--hold-seeds", seeds);
  const int effect_seeds = Arg(argc, argv, "--effect-seeds", 3);
  const std::string noise_test = Text(argc, argv, "--slip-noise-test");
  if (!noise_test.empty() && noise_test != "windows" && noise_test != "onset") {
    std::fprintf(stderr, "--slip-noise-test: windows or onset, not \"%s\"\n", noise_test.c_str());
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dir = (std::filesystem::temp_directory_path() / "vtp_accuracy_sweep").string();
  std::filesystem::create_directories(dir);
  std::printf(
      "accuracy_sweep: %d sensors (seeds 1..%d), 60 s hold on %d; calibration files in %s\n", seeds,
      seeds, hold_seeds, dir.c_str());
  Samples mismatch;
  std::vector<Condition> conditions = StandardConditions();
  for (const Condition& c : KernelConditions()) conditions.push_back(c);
  for (const Condition& c : MonotoneConditions()) conditions.push_back(c);
  const std::string only = Text(argc, argv, "--only");
  const std::string effects = Text(argc, argv, "--effects");
  const std::string noise_k = Text(argc, argv, "--slip-noise-k");
  const std::string min_speed = Text(argc, argv, "--slip-min-speed");
  const bool slips_only = Flag(argc, argv, "--slips-only");
  const bool above_break = Flag(argc, argv, "--centroid-above-break");
  const bool above_make = Flag(argc, argv, "--centroid-above-make");
  const int hold_placements = Arg(argc, argv, "--hold-placements", 1);
  const int hold_from = Arg(argc, argv, "--hold-from", 0);
  const int seed_from = Arg(argc, argv, "--seed-from", 1);  // sensors seed_from..seeds
  const bool holds_only = Flag(argc, argv, "--holds-only");
  for (const Condition& c : conditions) {
    if (!Listed(only, c.name)) continue;
    Samples all;
    for (int seed = seed_from; seed <= seeds; ++seed) {
      const vtp::CalibrationData cal = Calibrate(c, seed, dir, seed == seed_from);
      Grid grid;
      grid.hold_s = seed <= hold_seeds ? 60 : 0;
      if (!noise_k.empty()) grid.slip_noise_k = std::atof(noise_k.c_str());
      if (!min_speed.empty()) grid.slip_min_speed_m_s = std::atof(min_speed.c_str());
      if (!noise_test.empty()) grid.slip_noise_test = noise_test;
      grid.centroid_above_break = above_break;
      grid.centroid_above_make = above_make;
      grid.hold_placements = hold_placements;
      grid.hold_first_placement = hold_from;
      grid.slip_trials = !holds_only;
      grid.trace_holds = Flag(argc, argv, "--trace-holds");
      if (!slips_only && !holds_only) all.Append(MeasureStatic(c, cal, seed, grid));
      const Samples slip = MeasureSlip(c, cal, seed, grid);
      if (hold_placements > 1 || hold_from > 0) {
        std::printf("  %s sensor %d false slips per hold (placements %d..%d):", c.name.c_str(),
                    seed, hold_from, hold_placements - 1);
        for (const int n : slip.hold_false_each) std::printf(" %d", n);
        std::printf("; peak measure / limit:");
        for (const double m : slip.hold_peak_each) std::printf(" %.3f", m);
        std::printf("\n");
        std::fflush(stdout);
      }
      all.Append(slip);
    }
    std::printf("%s:\n", c.name.c_str());
    Print(c.name, all);
    const Samples resolved = Subset(all, Resolved);
    Row((c.name + " 15mm-in").c_str(), "centroid", resolved.centroid_pitch, "pitch");
    Row((c.name + " 15mm-in").c_str(), "force", resolved.force_percent, "%");
    Row((c.name + " 15mm-in").c_str(), "orientation (lines)", resolved.orientation_deg, "deg");
    Breakdown(all, Grid{});
    std::fflush(stdout);
    if (c.name == "mismatch") mismatch = all;
  }
  if (Listed(only, "mismatch")) {
    std::printf("\ngoals (mismatched sensor, fitted calibration, p95 over the sweep):\n");
    Goals(mismatch);
  }
  if (Flag(argc, argv, "--by-effect")) {
    std::printf("\nby effect (lab preset, fitted; p95 of static cases, and slips; %d sensors):\n",
                effect_seeds);
    std::vector<Calibration> calibrations;
    if (!Flag(argc, argv, "--effect-no-ratio")) calibrations.push_back(Calibration::kFitted);
    if (Flag(argc, argv, "--effect-kernel")) calibrations.push_back(Calibration::kFittedKernel);
    if (Flag(argc, argv, "--effect-monotone")) {
      calibrations.push_back(Calibration::kFittedMonotoneKernel);
    }
    const auto run_line = [&](const Condition& c) {
      Samples s;
      std::vector<double> step_ms, noise_um, gain_first, gain_long;
      for (int seed = 1; seed <= effect_seeds; ++seed) {
        const vtp::CalibrationData cal = Calibrate(c, seed, dir);
        Grid grid;
        grid.hold_s = 10;
        if (!noise_k.empty()) grid.slip_noise_k = std::atof(noise_k.c_str());
        if (!min_speed.empty()) grid.slip_min_speed_m_s = std::atof(min_speed.c_str());
        if (!noise_test.empty()) grid.slip_noise_test = noise_test;
        grid.centroid_above_break = above_break;
        grid.centroid_above_make = above_make;
        if (!slips_only) s.Append(MeasureStatic(c, cal, seed, grid));
        const Samples slip = MeasureSlip(c, cal, seed, grid);
        step_ms.push_back(slip.LatencyMs(10));
        const SlipFollow& f = slip.Follow(10);
        noise_um.push_back(1e6 * f.noise_m);
        gain_first.push_back(f.gain_first);
        gain_long.push_back(f.gain_long);
        s.Append(slip);
      }
      const Samples r = Subset(s, Resolved);
      std::printf(
          "  %-24s all: centroid %.4f pitch, force %.3f %%, orientation %.3f deg | 15 mm "
          "interior: %.4f, %.3f %%, %.3f deg | slip precision %d/%d, recall %d/%d, latency "
          "p95 %.2f ms, false slips %d in %.0f s of hold\n",
          c.name.c_str(), Quantile(s.centroid_pitch, 0.95), Quantile(s.force_percent, 0.95),
          Quantile(s.orientation_deg, 0.95), Quantile(r.centroid_pitch, 0.95),
          Quantile(r.force_percent, 0.95), Quantile(r.orientation_deg, 0.95), s.correct, s.reported,
          s.recalled, s.true_slips, Quantile(s.latency_ms, 0.95), s.hold_false_slips, s.hold_s);
      if (slips_only) {
        Breakdown(s, Grid{});
        PerSensor("5 mm/s step latency (ms)", step_ms);
        PerSensor("its centroid noise (um)", noise_um);
        PerSensor("its gain, 10 frames", gain_first);
        PerSensor("its gain, 64 frames", gain_long);
      }
      std::fflush(stdout);
    };
    const auto suffix_of = [](Calibration k) {
      return k == Calibration::kFittedKernel           ? " +kernel"
             : k == Calibration::kFittedMonotoneKernel ? " +monotone+kernel"
                                                       : "";
    };
    for (const std::string& effect : EffectNames()) {
      if (!Listed(effects, effect)) continue;
      std::vector<Condition> lines;
      for (const Calibration k : calibrations) {
        const std::size_t first = lines.size();
        const std::string kinds = Text(argc, argv, "--effect-lines");  // only,without
        if (Listed(kinds, "only")) lines.push_back(LabWithOnly(effect, k));
        if (Listed(kinds, "without")) lines.push_back(LabWithout(effect, k));
        for (std::size_t i = first; i < lines.size(); ++i) lines[i].name += suffix_of(k);
      }
      for (const Condition& c : lines) run_line(c);
    }
    if (Flag(argc, argv, "--effect-groups")) {
      for (const Calibration k : calibrations) {
        Condition whole = LabWithoutThese({}, k);
        whole.name = std::string("the whole preset") + suffix_of(k);
        run_line(whole);
        Condition memoryless = LabWithoutThese(HistoryEffectNames(), k);
        memoryless.name = std::string("only the memoryless") + suffix_of(k);
        run_line(memoryless);
        Condition history = LabWithoutThese(MemorylessEffectNames(), k);
        history.name = std::string("only the history") + suffix_of(k);
        run_line(history);
      }
    }
  }
  std::printf("\n%.0f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
