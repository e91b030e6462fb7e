#pragma once
/// @file
/// ShearSlip: contacts tracked across frames, their shear displacement and velocity, and
/// the optical three-axis paper's tactile flags — TOUCH, SLIP, OVER — with slip and
/// over-force events and the soft/hard stiffness class.
///
/// Per ContactSet (ShearSlipTracker::Update), with t the message's origin_ns (the sensor
/// sample's time; velocities come from stamp differences, never frame counts):
///  - Association: each track predicts its centroid (last + velocity·dt); pairs of track
///    and contact closer than `gate_m` are matched greedily, nearest first. An unmatched
///    contact starts a track with a new id; an unmatched track ends (no coasting: the
///    upstream hysteresis keeps contacts steady).
///  - shear_x_m, shear_y_m: centroid displacement since the track started (the paper's
///    shear from the grey-value centroid's displacement). velocity_*: least-squares slope
///    of the last `velocity_frames` centroids against their stamps (SlipVelocityEstimator).
///  - TOUCH while force > touch_force_n (F_L); OVER while force > over_force_n (F_H);
///    each clears `force_hysteresis_n` below its limit. kOver is emitted when OVER sets.
///  - SLIP. The paper slips "when the time derivative of centroid displacement exceeds
///    dr", with dr = 0.004 mm a displacement: the derivative is taken per sampling step.
///    Here the per-step displacement is d = |v|·step, v the least-squares velocity and
///    step = slip_step_s, or (slip_step_s = 0, the default) the mean frame interval of the
///    velocity window from the stamps — the literal frame-to-frame reading, which at
///    1.9 kHz is a speed threshold of dr·1900 = 7.6 mm/s. Set slip_step_s for a threshold
///    that does not depend on the frame rate (speed = slip_dr_m / slip_step_s).
///    Only a touching track with a full velocity window is tested, and a SLIP starts only
///    when that whole window lies within TOUCH and the normal load is steady,
///    |dF/dt| / F ≤ slip_max_load_rate_per_s (least-squares slope over the same window):
///    while a press ramps up, taxels join the contact's rim one after another and its
///    centroid jumps by a fraction of a pitch, which the velocity reads as slip.
///    SLIP starts when d > slip_dr_m has held for slip_confirm_s, and ends when
///    d < slip_end_ratio·slip_dr_m has held for slip_confirm_s and SLIP has lasted
///    slip_min_duration_s. The window length trades delay for noise: 16 frames is the
///    shortest without false slips at TactileSim's noise that still flags a 20 mm/s slip
///    within 5 ms (the measurements: docs/tactile.md#why-these-defaults-and-what-was-tried).
///  - SLIP against the contact's own noise (slip_noise_k > 0; slip_dr_m and slip_step_s
///    then unused): SlipSignificance's test — the slope over the last 8, 16, 32 and 64
///    centroids against max(k σ_v(N), slip_min_speed_m_s), σ the centroid's noise from
///    its second differences (averaged over slip_noise_tau_s) — starts SLIP when any
///    window exceeds its threshold and ends it when none exceeds slip_end_ratio of it,
///    with the same confirm, duration, TOUCH and load-rate rules. The noise is averaged
///    only while a slip may start (touching, load steady) and tested once 64 second
///    differences are in. The limit it works against: docs/accuracy.md.
///    slip_noise_test: onset replaces the windows by the onset-aware fit (slip_onset.h):
///    for each candidate onset τ in the last 64 frames, the centroid still before τ and
///    moving linearly after it, the slope's intercept anchored at the stick level; the
///    largest |v̂_τ| / max(k σ_v(τ), slip_min_speed_m_s) over τ is the measure. The maximum is
///    over more tests than the windows'; on the accuracy sweep's holds it peaked at 6.63 σ,
///    so k 7 serves both (docs/accuracy.md).
///  - Stiffness: when TOUCH sets, the force is noted; stiffness_dt_s (Δt) later the
///    increment ΔF classifies the object soft (ΔF < soft_df_n) or hard. This assumes the
///    approach keeps pushing through Δt, as the paper's velocity generator does.
///    ContactSet has no field for it yet: read it with ShearSlipTracker::stiffness().
///
/// Events: kSlipStarted, kSlipEnded (also when a slipping track ends), kOver; contact_id
/// is the track id, flags the array's flags after the frame (OR over tracks; kFlagSearch
/// when none touches), force_n the contact's. MOVE is the controller's to set.
///
/// Bad input — a stamp not after the previous one, a count out of range, a non-finite
/// centroid or force — is counted and skipped.
///
/// Ports: in `features` (ContactSet, from ContactFeatures); out `contacts` (ContactSet:
/// the input with id, shear and velocity filled, same order), out `events`
/// (TactileEvent). (The input is not called `contacts` too: the graph loader looks ports
/// up by name alone.)
///
///   left_slip:
///     kind: ShearSlip
///     params: {gate_m: 0.005, velocity_frames: 16, slip_dr_m: 4.0e-6, slip_step_s: 0,
///              touch_force_n: 0.5, over_force_n: 1.8}

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/tactile/contact_events.h"
#include "stages/tactile/slip_significance.h"
#include "stages/tactile/slip_velocity.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct ShearSlipParams {
  double gate_m = 0.005;
  int velocity_frames = 16;
  double slip_dr_m = 0.004e-3;
  double slip_step_s = 0;
  double slip_end_ratio = 0.5;
  double slip_confirm_s = 0;
  double slip_min_duration_s = 0.005;
  double touch_force_n = 0.5;
  double over_force_n = 1.8;
  double force_hysteresis_n = 0.05;
  double stiffness_dt_s = 0.1;
  double soft_df_n = 0.08;
  double slip_max_load_rate_per_s = 1.0;
  double slip_noise_k = 0;
  double slip_noise_tau_s = 0.5;
  double slip_min_speed_m_s = 0.001;
  std::string slip_noise_test = "windows";

  template <class V>
  void Visit(V& v) {
    v("gate_m", gate_m, "largest centroid distance from a track's prediction to match it")
        .Positive();
    v("velocity_frames", velocity_frames, "frames in the least-squares velocity (2..64)")
        .InRange(2, SlipVelocityEstimator::kMaxFrames);
    v("slip_dr_m", slip_dr_m, "dr: centroid displacement per derivative step that is slip")
        .Positive();
    v("slip_step_s", slip_step_s, "derivative step of dr; 0: one frame interval (stamps)")
        .NonNegative();
    v("slip_end_ratio", slip_end_ratio, "slip ends below this fraction of dr").Above(0).AtMost(1);
    v("slip_confirm_s", slip_confirm_s, "slip must exceed (or stay below) its limit this long")
        .NonNegative();
    v("slip_min_duration_s", slip_min_duration_s, "shortest SLIP episode").NonNegative();
    v("touch_force_n", touch_force_n, "F_L: TOUCH above this force").NonNegative();
    v("over_force_n", over_force_n, "F_H: OVER above this force")
        .AboveField(touch_force_n, "touch_force_n");
    v("force_hysteresis_n", force_hysteresis_n, "TOUCH and OVER clear this far below")
        .NonNegative()
        .Satisfies("below over_force_n - touch_force_n",
                   [this](double h) { return h < over_force_n - touch_force_n; });
    v("stiffness_dt_s", stiffness_dt_s, "Δt after TOUCH at which ΔF classifies stiffness")
        .Positive();
    v("soft_df_n", soft_df_n, "soft if the force rose less than this within Δt").NonNegative();
    v("slip_max_load_rate_per_s", slip_max_load_rate_per_s,
      "no slip starts while |dF/dt| / F exceeds this (the contact is growing); 0: no limit")
        .NonNegative();
    v("slip_noise_k", slip_noise_k,
      "> 0: SLIP when the centroid's slope exceeds this many of its noise's sigmas (over "
      "8..64 frames; slip_dr_m unused); 0: the paper's dr")
        .NonNegative();
    v("slip_noise_tau_s", slip_noise_tau_s, "averaging time of the centroid noise estimate")
        .Positive();
    v("slip_min_speed_m_s", slip_min_speed_m_s,
      "with slip_noise_k: no slower slope is slip, however quiet the contact")
        .Positive();
    v("slip_noise_test", slip_noise_test,
      "with slip_noise_k: windows (free slopes over 8..64 frames) or onset (the slope "
      "after each candidate onset in the last 64 frames, anchored at the stick level)")
        .OneOf({"windows", "onset"});
  }
};

/// Events of one ShearSlip frame (worst case: every track ends slipping, every contact
/// is new and over the limit, or each track starts or ends a slip and goes over).
using ShearSlipEventBuffer = TactileEventBuffer<3 * ContactSet::kMaxContacts>;

/// The pure algorithm; fixed capacity, never allocates.
class ShearSlipTracker {
 public:
  enum class Result : std::uint8_t {
    kOk,
    kStaleTime,   ///< the stamp is not after the previous frame's
    kBadContact,  ///< count out of range, or a non-finite centroid or force
  };

  explicit ShearSlipTracker(const ShearSlipParams& p);

  /// Tracks the contacts of one frame taken at `t_ns`. Fills `out` (the input, with id,
  /// shear and velocity) and `events` (cleared first). On a result other than kOk
  /// nothing changes.
  Result Update(const ContactSet& in, std::int64_t t_ns, ContactSet& out,
                ShearSlipEventBuffer& events);
  void Reset();

  /// The array's flags after the last frame.
  std::uint32_t flags() const { return flags_; }
  /// The stiffness class of track `id`, kUnknown if not (yet) known or not tracked.
  StiffnessClass stiffness(std::int32_t id) const;
  /// Track `id`'s slip measure against its limit in the last frame while a slip could
  /// start (settled, not slipping; a SLIP starts above 1), else 0; 0 if not tracked. For
  /// the margin a hold keeps (bench/accuracy_sweep).
  double start_measure(std::int32_t id) const;

 private:
  static constexpr int kMax = ContactSet::kMaxContacts;

  struct Track {
    bool active = false;
    std::int32_t id = 0;
    double anchor_x_m = 0;
    double anchor_y_m = 0;
    double x_m = 0;
    double y_m = 0;
    double vx_m_s = 0;
    double vy_m_s = 0;
    double force_n = 0;
    std::int64_t t_ns = 0;
    std::uint32_t flags = 0;
    std::int64_t condition_since_ns = -1;  // slip start (or end) condition first met
    std::int64_t slip_since_ns = 0;
    std::int64_t touch_since_ns = 0;
    double touch_force_n = 0;
    StiffnessClass stiffness = StiffnessClass::kUnknown;
    int touch_frames = 0;        // frames since TOUCH set (saturates at velocity_frames)
    double load_rate_per_s = 0;  // least-squares dF/dt / F over the velocity window
    double start_measure = 0;    // measure / limit while a slip could start, else 0
    SlipVelocityEstimator velocity;
    SlipVelocityEstimator load;              // (force, taxels) over the same window
    SlipSignificance significance{0, 1, 1};  // with slip_noise_k > 0
  };

  /// Matches input contacts to active tracks; match_[j] is the track slot or -1.
  void Associate(const ContactSet& in, std::int64_t t_ns);
  void StartTrack(Track& track, const ContactSet::Contact& c);
  void Step(Track& track, const ContactSet::Contact& c, std::int64_t t_ns,
            ShearSlipEventBuffer& events);
  /// `settled`: Settled(track) for this frame.
  void UpdateSlip(Track& track, std::int64_t t_ns, bool settled, ShearSlipEventBuffer& events);
  /// Touching for a full velocity window, the load steady: a slip may start.
  bool Settled(const Track& track) const;

  ShearSlipParams p_;
  std::array<Track, kMax> tracks_;
  std::array<int, kMax> match_{};
  std::int32_t next_id_ = 1;
  std::int64_t last_t_ns_ = 0;
  bool started_ = false;
  std::uint32_t flags_ = kFlagSearch;
};

class ShearSlip final : public StageOf<ShearSlip> {
 public:
  using Params = ShearSlipParams;
  static constexpr std::string_view kKind = "ShearSlip";
  static constexpr std::string_view kDoc =
      "tracks contacts: shear displacement, velocity, TOUCH/SLIP/OVER flags and events, "
      "stiffness class";

  explicit ShearSlip(const Params& p) : tracker_(p) {}
  void Process() override;

  const ShearSlipTracker& tracker() const { return tracker_; }

  InputPort<ContactSet> features{*this, "features"};
  OutputPort<ContactSet> contacts{*this, "contacts"};
  OutputPort<TactileEvent> events{*this, "events"};

 private:
  ShearSlipTracker tracker_;
  Message<ContactSet> message_;
  ContactSet out_;
  ShearSlipEventBuffer events_;
};

}  // namespace vtp
