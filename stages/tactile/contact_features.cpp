#include "stages/tactile/contact_features.h"

#include <algorithm>
#include <bit>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pipeline/params.h"

namespace vtp {

namespace {

/// No NaN or infinity: a float is non-finite when its exponent bits are all ones.
/// Integer tests, four vectors at a time into independent accumulators.
bool AllFinite(std::span<const float> values) {
  constexpr std::uint32_t kExponent = 0x7f800000u;
  const float* p = values.data();
  const std::size_t n = values.size();
  std::size_t i = 0;
  std::uint32_t bad = 0;
#if defined(__SSE2__)
  const __m128i exponent = _mm_set1_epi32(static_cast<int>(kExponent));
  auto test = [&exponent](const float* q) {
    const __m128i e = _mm_and_si128(_mm_castps_si128(_mm_loadu_ps(q)), exponent);
    return _mm_cmpeq_epi32(e, exponent);
  };
  __m128i a = _mm_setzero_si128(), b = a, c = a, d = a;
  for (; i + 16 <= n; i += 16) {
    a = _mm_or_si128(a, test(p + i));
    b = _mm_or_si128(b, test(p + i + 4));
    c = _mm_or_si128(c, test(p + i + 8));
    d = _mm_or_si128(d, test(p + i + 12));
  }
  bad = static_cast<std::uint32_t>(
      _mm_movemask_epi8(_mm_or_si128(_mm_or_si128(a, b), _mm_or_si128(c, d))));
#endif
  for (; i < n; ++i) {
    bad |=
        static_cast<std::uint32_t>((std::bit_cast<std::uint32_t>(p[i]) & kExponent) == kExponent);
  }
  return bad == 0;
}

}  // namespace

ContactFeatureExtractor::ContactFeatureExtractor(const ContactFeaturesParams& p, int max_taxels)
    : p_(p),
      segmenter_(max_taxels),
      noise_(p.noise_frames, max_taxels),
      window_(p.window_frames, p.window_frames > 1 ? max_taxels : 1),
      prev_runs_(static_cast<std::size_t>(max_taxels)),
      overlap_(static_cast<std::size_t>(max_taxels), 0),
      claim_(static_cast<std::size_t>(max_taxels), -1),
      claim_overlap_(static_cast<std::size_t>(max_taxels), 0),
      slot_of_(static_cast<std::size_t>(max_taxels), -1),
      order_(static_cast<std::size_t>(max_taxels)) {
  ValidateParams(p_);
}

double ContactFeatureExtractor::make_threshold_pa() const {
  return std::max(p_.threshold_pa, p_.noise_k * noise_.std_pa());
}

void ContactFeatureExtractor::Reset() {
  window_.Reset();
  noise_.Reset();
  prev_count_ = 0;
  rows_ = 0;
  cols_ = 0;
}

void ContactFeatureExtractor::MatchPrevious(int regions) {
  for (int s = 0; s < regions; ++s) {
    claim_[static_cast<std::size_t>(s)] = -1;
    claim_overlap_[static_cast<std::size_t>(s)] = 0;
  }
  std::int32_t* overlap = overlap_.data();
  for (int k = 0; k < prev_count_; ++k) {
    // Count the contact's taxels per current region. Neighbours mostly share a region, so
    // runs of one region are counted in registers and added when the region changes; the
    // regions added to are remembered (up to kTouched) to clear overlap_ afterwards.
    constexpr int kTouched = 32;
    std::array<int, kTouched> touched;
    int touched_count = 0;
    int best = -1;
    std::int32_t best_overlap = 0;
    int region = -1;
    std::int32_t label = 0;
    std::int32_t run = 0;
    auto flush = [&] {
      if (region < 0 || run == 0) return;
      const std::int32_t n = overlap[region] += run;
      if (touched_count < kTouched) touched[static_cast<std::size_t>(touched_count)] = region;
      ++touched_count;
      if (n > best_overlap) {
        best_overlap = n;
        best = region;
      }
    };
    const int begin = prev_begin_[static_cast<std::size_t>(k)];
    const int end = prev_begin_[static_cast<std::size_t>(k) + 1];
    for (int i = begin; i < end; ++i) {
      const TaxelRun& r = prev_runs_[static_cast<std::size_t>(i)];
      for (std::int32_t p = r.padded; p < r.padded + r.length; ++p) {
        const std::int32_t l = segmenter_.LabelAt(p);
        if (l != label) {
          label = l;
          const int s = l == 0 ? -1 : segmenter_.SegmentOfLabel(l);
          if (s != region) {
            flush();
            region = s;
            run = 0;
          }
        }
        ++run;
      }
    }
    flush();
    if (touched_count <= kTouched) {
      for (int i = 0; i < touched_count; ++i) overlap[touched[static_cast<std::size_t>(i)]] = 0;
    } else {
      std::fill_n(overlap, regions, 0);
    }
    if (best >= 0 && best_overlap > claim_overlap_[static_cast<std::size_t>(best)]) {
      claim_[static_cast<std::size_t>(best)] = k;
      claim_overlap_[static_cast<std::size_t>(best)] = best_overlap;
    }
  }
}

void ContactFeatureExtractor::FillContact(const ContactSegment& s, const TaxelGrid& grid,
                                          double radius_m, ContactSet::Contact& out) const {
  const double pitch = grid.pitch_m;
  const double area = pitch * pitch;
  out = ContactSet::Contact{};
  out.x_m = s.x * pitch;
  out.y_m = s.y * pitch;
  out.force_n = s.sum_pa * area;
  double orientation = s.major_axis_rad();
  if (orientation <= -M_PI / 2) orientation += M_PI;  // atan2(-0, x < 0) = -π
  out.orientation_rad = orientation;
  const double major = s.major_moment(), minor = s.minor_moment();
  out.eccentricity = major > 0 ? std::sqrt(std::max(0.0, 1 - minor / major)) : 0.0;
  out.area_m2 = s.taxels * area;
  out.peak_pressure_pa = s.peak_pa;
  out.taxels = s.taxels;
  if (radius_m > 0) out.phi_rad = (out.x_m - 0.5 * (grid.cols - 1) * pitch) / radius_m;
}

void ContactFeatureExtractor::CentroidAbove(int s, const TaxelGrid& grid, float floor_pa,
                                            double radius_m, ContactSet::Contact& out) const {
  const std::int32_t stride = segmenter_.PaddedIndex(1, 0) - segmenter_.PaddedIndex(0, 0);
  double sum = 0, sum_x = 0, sum_y = 0;
  for (const TaxelRun& r : segmenter_.runs()) {
    if (segmenter_.SegmentOf(r) != s) continue;
    const int row = r.padded / stride - 1, col = r.padded % stride - 1;
    for (int j = 0; j < r.length; ++j) {
      const double w = std::max(
          0.0, grid.values[static_cast<std::size_t>(row * grid.cols + col + j)] - double{floor_pa});
      sum += w;
      sum_x += w * (col + j);
      sum_y += w * row;
    }
  }
  if (!(sum > 0)) return;  // every taxel at the threshold: the pressure's centroid stays
  out.x_m = sum_x / sum * grid.pitch_m;
  out.y_m = sum_y / sum * grid.pitch_m;
  if (radius_m > 0) out.phi_rad = (out.x_m - 0.5 * (grid.cols - 1) * grid.pitch_m) / radius_m;
}

void ContactFeatureExtractor::FitOrientation(int s, const TaxelGrid& grid,
                                             ContactSet::Contact& out) {
  // The region's bounding box from its runs, and one taxel around it.
  const std::int32_t stride = segmenter_.PaddedIndex(1, 0) - segmenter_.PaddedIndex(0, 0);
  int row0 = grid.rows, row1 = -1, col0 = grid.cols, col1 = -1;
  for (const TaxelRun& r : segmenter_.runs()) {
    if (segmenter_.SegmentOf(r) != s) continue;
    const int row = r.padded / stride - 1, col = r.padded % stride - 1;
    row0 = std::min(row0, row), row1 = std::max(row1, row);
    col0 = std::min(col0, col), col1 = std::max(col1, col + r.length - 1);
  }
  row0 = std::max(row0 - 1, 0), row1 = std::min(row1 + 1, grid.rows - 1);
  col0 = std::max(col0 - 1, 0), col1 = std::min(col1 + 1, grid.cols - 1);
  const int rows = row1 - row0 + 1, cols = col1 - col0 + 1;
  ++fits_;
  if (rows < 1 || cols < 1 || rows * cols > kMaxWindowTaxels) {
    ++fit_fallbacks_;
    return;
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int owner = segmenter_.SegmentAt(segmenter_.PaddedIndex(row0 + r, col0 + c));
      fit_use_[static_cast<std::size_t>(r * cols + c)] = owner == s || owner < 0;
    }
  }
  const ShapeFitWindow window{
      row0, col0, rows,
      cols, grid, std::span<const std::uint8_t>(fit_use_.data(), fit_use_.size())};
  const HertzFitResult fit = FitHertzEllipse(
      window, HertzStartFromMoments(segmenter_.segments()[static_cast<std::size_t>(s)]));
  // The angle the fit is sure of to within fit_max_angle_sigma_rad at the frame's noise;
  // otherwise the data do not fix it and the moments' (a choice, not a measurement) stay.
  const double sigma_pa = std::max(noise_.std_pa(), p_.threshold_pa / std::max(p_.noise_k, 1.0));
  if (!fit.ok || !(fit.angle_rad_per_pa * sigma_pa <= p_.fit_max_angle_sigma_rad)) {
    ++fit_fallbacks_;
    return;
  }
  out.orientation_rad = fit.ellipse.angle_rad;
}

void ContactFeatureExtractor::RememberRuns(int count) {
  // Group the runs of the contacts kept by output slot: count, then place.
  const std::span<const TaxelRun> runs = segmenter_.runs();
  std::array<int, kMax + 1> cursor{};
  for (const TaxelRun& r : runs) {
    const std::int32_t slot = slot_of_[static_cast<std::size_t>(segmenter_.SegmentOf(r))];
    if (slot >= 0) ++cursor[static_cast<std::size_t>(slot) + 1];
  }
  prev_begin_[0] = 0;
  for (int i = 0; i < count; ++i) {
    prev_begin_[static_cast<std::size_t>(i) + 1] =
        prev_begin_[static_cast<std::size_t>(i)] + cursor[static_cast<std::size_t>(i) + 1];
    cursor[static_cast<std::size_t>(i)] = prev_begin_[static_cast<std::size_t>(i)];
  }
  for (const TaxelRun& r : runs) {
    const std::int32_t slot = slot_of_[static_cast<std::size_t>(segmenter_.SegmentOf(r))];
    if (slot >= 0)
      prev_runs_[static_cast<std::size_t>(cursor[static_cast<std::size_t>(slot)]++)] = r;
  }
  for (int i = 0; i < count; ++i) {
    slot_of_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])] = -1;
  }
}

ContactFeatureExtractor::Result ContactFeatureExtractor::Update(const TaxelGrid& grid,
                                                                double cylinder_radius_m,
                                                                ContactSet& contacts,
                                                                ContactEventBuffer& events) {
  const std::int64_t taxels = std::int64_t{grid.rows} * grid.cols;
  if (grid.rows < 1 || grid.cols < 1 || taxels > max_taxels() || !(grid.pitch_m > 0) ||
      grid.values.size() < static_cast<std::size_t>(taxels)) {
    return Result::kBadShape;
  }
  const std::span<const float> values =
      grid.values.first(static_cast<std::size_t>(grid.rows * grid.cols));
  if (!AllFinite(values)) return Result::kNotFinite;

  // Another shape: the old contacts end (events below), everything else restarts.
  const bool reshaped = grid.rows != rows_ || grid.cols != cols_;
  if (reshaped) {
    window_.Reset();
    noise_.Reset();
    rows_ = grid.rows;
    cols_ = grid.cols;
  }
  events.Clear();

  std::span<const float> filtered = values;
  if (p_.window_frames > 1) filtered = window_.Push(values);
  // The noise of the filtered frames is what the threshold faces; a partial window is
  // noisier, so only full windows count.
  if (!noise_.done() && (p_.window_frames == 1 || window_.full())) {
    noise_.Offer(filtered, p_.threshold_pa);
  }
  const double make = make_threshold_pa();
  const auto brk = static_cast<float>(p_.hysteresis_ratio * make);
  const TaxelGrid view{grid.rows, grid.cols, grid.pitch_m, filtered};
  const int regions = segmenter_.Segment(
      view, brk, p_.connectivity == 4 ? Connectivity::kFour : Connectivity::kEight);
  if (reshaped) {
    for (int s = 0; s < regions; ++s) claim_[static_cast<std::size_t>(s)] = -1;
  } else {
    MatchPrevious(regions);
  }

  const std::span<const ContactSegment> segments = segmenter_.segments();
  int candidates = 0;
  for (int s = 0; s < regions; ++s) {
    if (claim_[static_cast<std::size_t>(s)] >= 0 ||
        segments[static_cast<std::size_t>(s)].peak_pa > make) {
      order_[static_cast<std::size_t>(candidates++)] = s;
    }
  }
  const int count = std::min(candidates, kMax);
  dropped_ += candidates - count;
  std::partial_sort(order_.begin(), order_.begin() + count, order_.begin() + candidates,
                    [&segments](std::int32_t a, std::int32_t b) {
                      const double fa = segments[static_cast<std::size_t>(a)].sum_pa;
                      const double fb = segments[static_cast<std::size_t>(b)].sum_pa;
                      return fa > fb || (fa == fb && a < b);
                    });

  std::array<bool, kMax> continued{};
  contacts.count = count;
  for (int i = 0; i < count; ++i) {
    const std::int32_t s = order_[static_cast<std::size_t>(i)];
    ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(i)];
    FillContact(segments[static_cast<std::size_t>(s)], view, cylinder_radius_m, c);
    if (p_.centroid_above_make) {
      CentroidAbove(s, view, static_cast<float>(make), cylinder_radius_m, c);
    } else if (p_.centroid_above_break) {
      CentroidAbove(s, view, brk, cylinder_radius_m, c);
    }
    if (p_.fit_orientation && c.eccentricity >= p_.fit_min_eccentricity) {
      FitOrientation(s, view, c);
    }
    const std::int32_t k = claim_[static_cast<std::size_t>(s)];
    if (k >= 0) {
      c.id = prev_id_[static_cast<std::size_t>(k)];
      continued[static_cast<std::size_t>(k)] = true;
    }
    slot_of_[static_cast<std::size_t>(s)] = i;
  }
  for (int i = count; i < kMax; ++i) contacts.contacts[static_cast<std::size_t>(i)] = {};

  const std::uint32_t flags = count > 0 ? kFlagTouch : kFlagSearch;
  for (int k = 0; k < prev_count_; ++k) {
    if (continued[static_cast<std::size_t>(k)]) continue;
    events.Add({0, TactileEvent::Kind::kContactBroken, prev_id_[static_cast<std::size_t>(k)], flags,
                prev_force_n_[static_cast<std::size_t>(k)]});
  }
  if (prev_count_ > 0 && count == 0) {
    events.Add({0, TactileEvent::Kind::kContactBroken, 0, flags, 0.0});
  }
  if (prev_count_ == 0 && count > 0) {
    double total_n = 0;
    for (int i = 0; i < count; ++i) {
      total_n += contacts.contacts[static_cast<std::size_t>(i)].force_n;
    }
    events.Add({0, TactileEvent::Kind::kContactMade, 0, flags, total_n});
  }
  for (int i = 0; i < count; ++i) {
    ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(i)];
    if (c.id != 0) continue;
    c.id = next_id_++;
    events.Add({0, TactileEvent::Kind::kContactMade, c.id, flags, c.force_n});
  }

  RememberRuns(count);
  prev_count_ = count;
  for (int i = 0; i < count; ++i) {
    prev_id_[static_cast<std::size_t>(i)] = contacts.contacts[static_cast<std::size_t>(i)].id;
    prev_force_n_[static_cast<std::size_t>(i)] =
        contacts.contacts[static_cast<std::size_t>(i)].force_n;
  }
  return Result::kOk;
}

ContactFeatures::ContactFeatures(const Params& p) : extractor_(p, kMaxTaxels) {}

void ContactFeatures::Process() {
  const Message<TactileFrame>* message = frames.ReadInPlace();
  if (message == nullptr) return;
  const TactileFrame& f = message->payload;
  const bool cylinder = f.layout == TactileLayout::kCylinder;
  if (f.unit != TactileUnit::kPressurePa || f.rows < 1 || f.cols < 1 || f.rows > kMaxTaxels ||
      f.cols > kMaxTaxels || f.size() > kMaxTaxels || (cylinder && !(f.radius_m > 0))) {
    CountBadInput();
    return;
  }
  const auto result =
      extractor_.Update(TaxelGrid::Of(f), cylinder ? f.radius_m : 0.0, set_, events_);
  if (result != ContactFeatureExtractor::Result::kOk) {
    CountBadInput();
    return;
  }
  set_.sensor_id = f.sensor_id;
  contacts.Emit(set_, message->origin_ns);
  for (TactileEvent e : events_.view()) {
    e.sensor_id = f.sensor_id;
    events.Emit(e, message->origin_ns);
  }
}

}  // namespace vtp
