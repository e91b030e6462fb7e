#pragma once
/// @file
/// ContactFeatures: contacts on a calibrated tactile array — segmentation, force,
/// centroid, orientation, eccentricity, area, peak and (on a cylinder) the object angle —
/// with a noise-derived threshold, hysteresis, and make/break events.
///
/// Per frame (ContactFeatureExtractor::Update):
///  1. Optional windowed average of the last `window_frames` frames (the visuo-tactile
///     paper's 20-frame filter). A boxcar of N frames delays every feature by (N − 1)/2
///     frames: 9.5 frames (5 ms) for N = 20 at 1.9 kHz. Default N = 1: no filter, no delay.
///  2. Noise: σ from the first `noise_frames` contact-free (filtered) frames
///     (ContactNoiseEstimator: RMS about zero; a frame whose peak exceeds 6 of its own
///     robust σ is not contact-free). Until that many were seen, σ is the estimate so far.
///  3. Thresholds with hysteresis, per taxel:
///       make  = max(threshold_pa, noise_k · σ)        break = hysteresis_ratio · make.
///     Regions are the 4- or 8-connected taxels above `break`. A region continues a
///     contact of the previous frame when it holds most of that contact's taxels (a
///     contact that splits continues in the part it overlaps most; contacts that merge
///     continue as the one with the larger overlap); any other region is a new contact
///     only if its peak is above `make`. So a contact is made above `make` and broken
///     only when none of its taxels stays above `break`: a force hovering near the
///     threshold does not chatter.
///  4. Up to ContactSet::kMaxContacts contacts, largest force first; more are dropped
///     (counted in dropped_contacts()).
///
/// Features of one contact (positions as ContactTruth: metres from the centre of taxel
/// (0, 0), x along columns, y along rows; p the filtered pressure of a region taxel, A the
/// taxel area pitch²):
///  - force_n = Σ p·A (the paper's P = ∫ p dS, with the pressure calibrated upstream);
///  - x_m, y_m: pressure-weighted centroid Σ p·x / Σ p (sub-taxel); with
///    `centroid_above_break`, Σ (p − b)·x / Σ (p − b), b the break threshold: a rim taxel
///    that crosses b joins or leaves with a weight near 0, where with p it moves the
///    centroid by b·d / Σ p at once (15–65 µm on the sweep's 8 mm sphere at 1.2 N, the
///    jumps a noise-scaled slip test reads as slip: docs/accuracy.md); with
///    `centroid_above_make`, Σ (p − m)⁺·x / Σ (p − m)⁺, m the make threshold: a faint
///    blob of taxels above b that a flickering rim taxel connects to the region joins
///    with weight ~0 too (with b its taxels, each up to m − b above b, jump the centroid
///    by tens of µm at once on a kernel-calibrated mismatched sensor: docs/accuracy.md);
///  - orientation_rad = ½·atan2(2μ11, μ20 − μ02), the major axis from +x toward +y, in
///    (−π/2, π/2], with μ the pressure-weighted central second moments of the region;
///    with `fit_orientation`, for contacts at least `fit_min_eccentricity` eccentric, the
///    angle of a Hertz ellipse fitted to the taxels (contact_shape_fit.h) where that fit's
///    noise σ is at most `fit_max_angle_sigma_rad` (tens of µs per contact: off by default);
///  - eccentricity = sqrt(1 − λ2/λ1) of those moments' eigenvalues λ1 ≥ λ2 (0 round,
///    → 1 for a line; 0 for a single taxel). The moments are of the taxel-sampled
///    pressure, not corrected for taxel size, so a small contact reads rounder than it is;
///  - area_m2 = taxels · A: the footprint above the break threshold (model-free; it
///    moves in whole taxels, see `taxels`);
///  - peak_pressure_pa: the largest filtered taxel pressure of the region;
///  - phi_rad (TactileLayout::kCylinder only): the grasping paper's object angle. Its
///    "φ = α·ρ" is dimensionally an arc length; with α the centroid's arc position s
///    along the columns (x) and ρ the radius, the angle is φ = s/ρ, measured from the
///    array's middle column: φ = (x_m − (cols − 1)·pitch/2) / radius_m. φ = 0 when the
///    contact is centred on the fingertip; positive toward increasing column.
///  - id: stable while the region continues (by overlap, above); ShearSlip assigns its
///    own track ids by nearest centroid.
///
/// Events (on `events`, in this order within a frame): kContactBroken per contact that
/// ended, then kContactBroken with contact_id 0 when the array has no contact left;
/// kContactMade with contact_id 0 when the array had none, then kContactMade per new
/// contact. force_n: the contact's (for a break, its last), for the array the total.
/// flags: kFlagTouch while any contact remains, otherwise kFlagSearch. A frame produces
/// at most 2·kMaxContacts + 2 events: give the `events` edge at least that capacity.
///
/// Bad input — a frame not in kPressurePa, of impossible size, with a non-finite value,
/// or a cylinder without a radius — is counted (Stage::CountBadInput) and skipped. A
/// frame of another size than the last restarts the window, noise estimate and contacts.
///
/// Ports: in `frames` (TactileFrame, kPressurePa); out `contacts` (ContactSet, every
/// frame, possibly empty), out `events` (TactileEvent).
///
///   left_contacts:
///     kind: ContactFeatures
///     params: {threshold_pa: 50, noise_frames: 100, noise_k: 6, hysteresis_ratio: 0.5,
///              connectivity: 8, window_frames: 1, fit_orientation: false}

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "pipeline/stage.h"
#include "stages/tactile/contact_events.h"
#include "stages/tactile/contact_noise.h"
#include "stages/tactile/contact_segmenter.h"
#include "stages/tactile/contact_shape_fit.h"
#include "stages/tactile/contact_window.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct ContactFeaturesParams {
  double threshold_pa = 50;
  int noise_frames = 100;
  double noise_k = 6;
  double hysteresis_ratio = 0.5;
  int connectivity = 8;
  int window_frames = 1;
  bool fit_orientation = false;
  double fit_min_eccentricity = 0.6;
  double fit_max_angle_sigma_rad = 0.0035;
  bool centroid_above_break = false;
  bool centroid_above_make = false;

  template <class V>
  void Visit(V& v) {
    v("threshold_pa", threshold_pa, "floor of the make threshold (taxel pressure)").NonNegative();
    v("noise_frames", noise_frames,
      "contact-free frames the noise σ is estimated from; 0: threshold_pa alone")
        .InRange(0, 1'000'000);
    v("noise_k", noise_k, "make threshold in noise σ: max(threshold_pa, noise_k·σ)").NonNegative();
    v("hysteresis_ratio", hysteresis_ratio,
      "break threshold / make threshold; taxels above break form the regions")
        .Above(0)
        .AtMost(1);
    v("connectivity", connectivity, "taxel neighbourhood of a region: 4 or 8")
        .Satisfies("4 or 8", [](int c) { return c == 4 || c == 8; });
    v("window_frames", window_frames,
      "frames in the moving average (delay (N-1)/2 frames); 1: none")
        .InRange(1, 256);
    v("fit_orientation", fit_orientation,
      "orientation of elongated contacts from a Hertz-ellipse fit to the taxels, not moments");
    v("fit_min_eccentricity", fit_min_eccentricity,
      "contacts at least this eccentric (by moments) are fitted; rounder keep the moments")
        .InRange(0.0, 1.0);
    v("fit_max_angle_sigma_rad", fit_max_angle_sigma_rad,
      "the fit's angle is used when its noise sigma is at most this; else the moments'");
    v("centroid_above_break", centroid_above_break,
      "centroid weighted by the pressure above the break threshold (a rim taxel joins with "
      "weight ~0: no jump); false: by the pressure");
    v("centroid_above_make", centroid_above_make,
      "centroid weighted by the pressure above the make threshold, taxels below it 0 (a "
      "faint blob the region gains through a rim taxel adds no weight); over "
      "centroid_above_break");
  }
};

/// Events of one ContactFeatures frame (worst case: every contact breaks and as many
/// new ones are made, plus the two array events).
using ContactEventBuffer = TactileEventBuffer<2 * ContactSet::kMaxContacts + 2>;

/// The pure algorithm. Scratch for grids of up to `max_taxels` taxels (of any shape,
/// beyond kMaxTaxels too) is allocated at construction; Update never allocates.
class ContactFeatureExtractor {
 public:
  enum class Result : std::uint8_t {
    kOk,
    kBadShape,   ///< rows or cols < 1, more than max_taxels, or pitch ≤ 0
    kNotFinite,  ///< a NaN or infinite taxel
  };

  ContactFeatureExtractor(const ContactFeaturesParams& p, int max_taxels);

  /// Processes one frame of pressures (Pa). `cylinder_radius_m` > 0 for a cylindrical
  /// sensor (fills phi_rad), 0 for a flat one. Fills `contacts` (count and contacts;
  /// sensor_id is the caller's) and `events` (cleared first; sensor_id 0). On a result
  /// other than kOk nothing changes.
  Result Update(const TaxelGrid& grid, double cylinder_radius_m, ContactSet& contacts,
                ContactEventBuffer& events);

  /// Forgets contacts, the window and the noise estimate.
  void Reset();

  bool noise_ready() const { return noise_.done(); }
  double noise_std_pa() const { return noise_.std_pa(); }
  double make_threshold_pa() const;
  double break_threshold_pa() const { return p_.hysteresis_ratio * make_threshold_pa(); }
  /// Contacts found beyond ContactSet::kMaxContacts, since construction.
  std::int64_t dropped_contacts() const { return dropped_; }
  int max_taxels() const { return segmenter_.max_taxels(); }
  /// Orientations taken from the ellipse fit, and fits that kept the moments' instead
  /// (not converged, or the contact's window over kMaxWindowTaxels), since construction.
  std::int64_t orientation_fits() const { return fits_; }
  std::int64_t orientation_fit_fallbacks() const { return fit_fallbacks_; }

 private:
  static constexpr int kMax = ContactSet::kMaxContacts;

  /// Which previous contact each region continues (claim_ per region, -1 for none).
  void MatchPrevious(int regions);
  /// x_m, y_m (and phi_rad) weighted by the pressure above `floor_pa` (0 below it) over
  /// segment `s`.
  void CentroidAbove(int s, const TaxelGrid& grid, float floor_pa, double radius_m,
                     ContactSet::Contact& out) const;
  void FillContact(const ContactSegment& s, const TaxelGrid& grid, double radius_m,
                   ContactSet::Contact& out) const;
  void RememberRuns(int count);
  /// Replaces `out.orientation_rad` with the ellipse fit's over region `s`, if it converges.
  void FitOrientation(int s, const TaxelGrid& grid, ContactSet::Contact& out);

  ContactFeaturesParams p_;
  ContactSegmenter segmenter_;
  ContactNoiseEstimator noise_;
  ContactFrameWindow window_;
  int rows_ = 0;
  int cols_ = 0;
  std::int32_t next_id_ = 1;
  std::int64_t dropped_ = 0;
  std::int64_t fits_ = 0;
  std::int64_t fit_fallbacks_ = 0;

  // The previous frame's contacts: ids, forces, and their taxels as runs, grouped by
  // contact: those of contact k are prev_runs_[prev_begin_[k], prev_begin_[k+1]).
  int prev_count_ = 0;
  std::array<std::int32_t, kMax> prev_id_{};
  std::array<double, kMax> prev_force_n_{};
  std::array<int, kMax + 1> prev_begin_{};
  std::vector<TaxelRun> prev_runs_;

  // Per-region scratch, all max_taxels long.
  std::vector<std::int32_t> overlap_;        // zero between uses
  std::vector<std::int32_t> claim_;          // previous contact continued, or -1
  std::vector<std::int32_t> claim_overlap_;  // its overlap
  std::vector<std::int32_t> slot_of_;        // output slot of a region, or -1 (between uses)
  std::vector<std::int32_t> order_;          // candidate regions
  std::array<std::uint8_t, kMaxWindowTaxels> fit_use_{};  // one contact's fit window
};

class ContactFeatures final : public StageOf<ContactFeatures> {
 public:
  using Params = ContactFeaturesParams;
  static constexpr std::string_view kKind = "ContactFeatures";
  static constexpr std::string_view kDoc =
      "contact segmentation and features (force, centroid, orientation, area, object angle) "
      "with noise threshold, hysteresis and make/break events";

  explicit ContactFeatures(const Params& p);
  void Process() override;

  const ContactFeatureExtractor& extractor() const { return extractor_; }

  InputPort<TactileFrame> frames{*this, "frames"};
  OutputPort<ContactSet> contacts{*this, "contacts"};
  OutputPort<TactileEvent> events{*this, "events"};

 private:
  ContactFeatureExtractor extractor_;
  ContactSet set_;
  ContactEventBuffer events_;
};

}  // namespace vtp
