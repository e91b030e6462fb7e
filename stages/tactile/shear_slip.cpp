#include "stages/tactile/shear_slip.h"

#include <cmath>

#include "pipeline/params.h"

namespace vtp {

ShearSlipTracker::ShearSlipTracker(const ShearSlipParams& p) : p_(p) {
  ValidateParams(p_);
  for (Track& t : tracks_) {
    t.velocity = SlipVelocityEstimator(p_.velocity_frames);
    t.load = SlipVelocityEstimator(p_.velocity_frames);
    t.significance =
        SlipSignificance(p_.slip_noise_k, p_.slip_noise_tau_s, p_.slip_min_speed_m_s,
                         p_.slip_noise_test == "onset" ? SlipSignificance::Test::kOnset
                                                       : SlipSignificance::Test::kWindows);
  }
}

void ShearSlipTracker::Reset() {
  for (Track& t : tracks_) t.active = false;
  started_ = false;
  flags_ = kFlagSearch;
}

StiffnessClass ShearSlipTracker::stiffness(std::int32_t id) const {
  for (const Track& t : tracks_) {
    if (t.active && t.id == id) return t.stiffness;
  }
  return StiffnessClass::kUnknown;
}

double ShearSlipTracker::start_measure(std::int32_t id) const {
  for (const Track& t : tracks_) {
    if (t.active && t.id == id) return t.start_measure;
  }
  return 0;
}

void ShearSlipTracker::Associate(const ContactSet& in, std::int64_t t_ns) {
  const double gate2 = p_.gate_m * p_.gate_m;
  std::array<std::array<double, kMax>, kMax> d2;  // [track][contact], < 0: not a candidate
  for (int i = 0; i < kMax; ++i) {
    const Track& t = tracks_[static_cast<std::size_t>(i)];
    const double dt_s = static_cast<double>(t_ns - t.t_ns) * 1e-9;
    const double px = t.x_m + t.vx_m_s * dt_s;
    const double py = t.y_m + t.vy_m_s * dt_s;
    for (int j = 0; j < in.count; ++j) {
      const ContactSet::Contact& c = in.contacts[static_cast<std::size_t>(j)];
      const double dx = c.x_m - px;
      const double dy = c.y_m - py;
      const double d = dx * dx + dy * dy;
      d2[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
          t.active && d <= gate2 ? d : -1.0;
    }
  }
  match_.fill(-1);
  std::array<bool, kMax> taken{};
  // Greedy, nearest pair first: at most kMax rounds over kMax × kMax pairs.
  for (;;) {
    int best_i = -1, best_j = -1;
    double best = 0;
    for (int i = 0; i < kMax; ++i) {
      if (taken[static_cast<std::size_t>(i)]) continue;
      for (int j = 0; j < in.count; ++j) {
        const double d = d2[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        if (d < 0 || match_[static_cast<std::size_t>(j)] >= 0) continue;
        if (best_i < 0 || d < best) {
          best = d;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (best_i < 0) break;
    taken[static_cast<std::size_t>(best_i)] = true;
    match_[static_cast<std::size_t>(best_j)] = best_i;
  }
}

void ShearSlipTracker::StartTrack(Track& t, const ContactSet::Contact& c) {
  t.active = true;
  t.id = next_id_++;
  t.anchor_x_m = c.x_m;
  t.anchor_y_m = c.y_m;
  t.vx_m_s = 0;
  t.vy_m_s = 0;
  t.flags = 0;
  t.condition_since_ns = -1;
  t.stiffness = StiffnessClass::kUnknown;
  t.touch_frames = 0;
  t.load_rate_per_s = 0;
  t.velocity.Reset();
  t.load.Reset();
  t.significance.Reset();
}

bool ShearSlipTracker::Settled(const Track& t) const {
  return (t.flags & kFlagTouch) != 0 && t.touch_frames >= p_.velocity_frames &&
         (p_.slip_max_load_rate_per_s == 0 ||
          std::fabs(t.load_rate_per_s) <= p_.slip_max_load_rate_per_s);
}

void ShearSlipTracker::UpdateSlip(Track& t, std::int64_t t_ns, bool settled,
                                  ShearSlipEventBuffer& events) {
  const bool slipping = (t.flags & kFlagSlip) != 0;
  const bool by_noise = p_.slip_noise_k > 0;
  const bool ready = by_noise ? t.significance.warm() : t.velocity.full();
  t.start_measure = 0;
  if ((t.flags & kFlagTouch) == 0 || !ready) {
    t.condition_since_ns = -1;
    if (slipping) {
      t.flags &= ~static_cast<std::uint32_t>(kFlagSlip);
      events.Add({0, TactileEvent::Kind::kSlipEnded, t.id, 0, t.force_n});
    }
    return;
  }
  // The measure against its limit: the step displacement against dr, or the slope against
  // its noise-scaled threshold (1).
  double measure = 0, limit = 1;
  if (by_noise) {
    measure = t.significance.Ratio();
  } else {
    const double step_s = p_.slip_step_s > 0 ? p_.slip_step_s : t.velocity.mean_interval_s();
    measure = std::hypot(t.vx_m_s, t.vy_m_s) * step_s;
    limit = p_.slip_dr_m;
  }
  if (settled && !slipping) t.start_measure = measure / limit;
  const bool condition =
      slipping ? measure < p_.slip_end_ratio * limit : settled && measure > limit;
  if (!condition) {
    t.condition_since_ns = -1;
    return;
  }
  if (t.condition_since_ns < 0) t.condition_since_ns = t_ns;
  const double held_s = static_cast<double>(t_ns - t.condition_since_ns) * 1e-9;
  if (held_s < p_.slip_confirm_s) return;
  if (!slipping) {
    t.flags |= kFlagSlip;
    t.slip_since_ns = t_ns;
    t.condition_since_ns = -1;
    events.Add({0, TactileEvent::Kind::kSlipStarted, t.id, 0, t.force_n});
  } else if (static_cast<double>(t_ns - t.slip_since_ns) * 1e-9 >= p_.slip_min_duration_s) {
    t.flags &= ~static_cast<std::uint32_t>(kFlagSlip);
    t.condition_since_ns = -1;
    events.Add({0, TactileEvent::Kind::kSlipEnded, t.id, 0, t.force_n});
  }
}

void ShearSlipTracker::Step(Track& t, const ContactSet::Contact& c, std::int64_t t_ns,
                            ShearSlipEventBuffer& events) {
  t.x_m = c.x_m;
  t.y_m = c.y_m;
  t.force_n = c.force_n;
  t.t_ns = t_ns;
  t.velocity.Add(t_ns, c.x_m, c.y_m);
  t.velocity.Velocity(t.vx_m_s, t.vy_m_s);
  t.load.Add(t_ns, c.force_n, c.taxels);
  double df_dt = 0, dtaxels_dt = 0;
  t.load.Velocity(df_dt, dtaxels_dt);
  t.load_rate_per_s = c.force_n > 0 ? df_dt / c.force_n : 0;

  const double f = c.force_n;
  if ((t.flags & kFlagTouch) == 0) {
    if (f > p_.touch_force_n) {
      t.flags |= kFlagTouch;
      t.touch_since_ns = t_ns;
      t.touch_force_n = f;
      t.stiffness = StiffnessClass::kUnknown;
      t.touch_frames = 0;
    }
  } else if (f < p_.touch_force_n - p_.force_hysteresis_n) {
    t.flags &= ~static_cast<std::uint32_t>(kFlagTouch);
  }
  if ((t.flags & kFlagTouch) != 0 && t.touch_frames < p_.velocity_frames) ++t.touch_frames;
  if ((t.flags & kFlagTouch) != 0 && t.stiffness == StiffnessClass::kUnknown &&
      static_cast<double>(t_ns - t.touch_since_ns) * 1e-9 >= p_.stiffness_dt_s) {
    t.stiffness =
        f - t.touch_force_n < p_.soft_df_n ? StiffnessClass::kSoft : StiffnessClass::kHard;
  }
  if ((t.flags & kFlagOver) == 0) {
    if (f > p_.over_force_n) {
      t.flags |= kFlagOver;
      events.Add({0, TactileEvent::Kind::kOver, t.id, 0, f});
    }
  } else if (f < p_.over_force_n - p_.force_hysteresis_n) {
    t.flags &= ~static_cast<std::uint32_t>(kFlagOver);
  }
  const bool settled = Settled(t);
  if (p_.slip_noise_k > 0) t.significance.Add(t_ns, c.x_m, c.y_m, settled);
  UpdateSlip(t, t_ns, settled, events);
}

ShearSlipTracker::Result ShearSlipTracker::Update(const ContactSet& in, std::int64_t t_ns,
                                                  ContactSet& out, ShearSlipEventBuffer& events) {
  if (started_ && t_ns <= last_t_ns_) return Result::kStaleTime;
  if (in.count < 0 || in.count > kMax) return Result::kBadContact;
  for (int j = 0; j < in.count; ++j) {
    const ContactSet::Contact& c = in.contacts[static_cast<std::size_t>(j)];
    if (!std::isfinite(c.x_m) || !std::isfinite(c.y_m) || !std::isfinite(c.force_n)) {
      return Result::kBadContact;
    }
  }
  started_ = true;
  last_t_ns_ = t_ns;
  events.Clear();
  Associate(in, t_ns);

  // Tracks nobody matched end; a slip in progress ends with them.
  std::array<bool, kMax> kept{};
  for (int j = 0; j < in.count; ++j) {
    if (match_[static_cast<std::size_t>(j)] >= 0) kept[static_cast<std::size_t>(match_[j])] = true;
  }
  for (int i = 0; i < kMax; ++i) {
    Track& t = tracks_[static_cast<std::size_t>(i)];
    if (!t.active || kept[static_cast<std::size_t>(i)]) continue;
    if ((t.flags & kFlagSlip) != 0) {
      events.Add({0, TactileEvent::Kind::kSlipEnded, t.id, 0, t.force_n});
    }
    t.active = false;
  }
  // New contacts take free slots.
  for (int j = 0; j < in.count; ++j) {
    if (match_[static_cast<std::size_t>(j)] >= 0) continue;
    for (int i = 0; i < kMax; ++i) {
      if (tracks_[static_cast<std::size_t>(i)].active) continue;
      StartTrack(tracks_[static_cast<std::size_t>(i)], in.contacts[static_cast<std::size_t>(j)]);
      match_[static_cast<std::size_t>(j)] = i;
      break;
    }
  }

  out = in;
  std::uint32_t flags = 0;
  for (int j = 0; j < in.count; ++j) {
    Track& t = tracks_[static_cast<std::size_t>(match_[static_cast<std::size_t>(j)])];
    const ContactSet::Contact& c = in.contacts[static_cast<std::size_t>(j)];
    Step(t, c, t_ns, events);
    ContactSet::Contact& o = out.contacts[static_cast<std::size_t>(j)];
    o.id = t.id;
    o.shear_x_m = c.x_m - t.anchor_x_m;
    o.shear_y_m = c.y_m - t.anchor_y_m;
    o.velocity_x_m_s = t.vx_m_s;
    o.velocity_y_m_s = t.vy_m_s;
    flags |= t.flags;
  }
  flags_ = (flags & kFlagTouch) != 0 ? flags : kFlagSearch;
  for (TactileEvent& e : events.mutable_view()) e.flags = flags_;
  return Result::kOk;
}

void ShearSlip::Process() {
  if (!features.Read(message_)) return;
  const auto result = tracker_.Update(message_.payload, message_.origin_ns, out_, events_);
  if (result != ShearSlipTracker::Result::kOk) {
    CountBadInput();
    return;
  }
  contacts.Emit(out_, message_.origin_ns);
  for (TactileEvent e : events_.view()) {
    e.sensor_id = message_.payload.sensor_id;
    events.Emit(e, message_.origin_ns);
  }
}

}  // namespace vtp
