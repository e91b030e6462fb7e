#pragma once
/// @file
/// OpticalContacts: the optical three-axis sensor's output (OpticalForces) as the
/// ContactSet and TactileEvents the grasp supervisor reads from any tactile sensor, so
/// that its optical mode runs on the camera-read sensor itself.
///
/// Per frame, one contact: the elements with at least `min_element_force_n` together — force the
/// sum of their normal forces, position the force-weighted mean of their spot centroids
/// (image px × `pixel_size_m`, image x and y as the sensor's x and y), shear the
/// force-weighted centroid displacement, velocity likewise; φ the inclination of the
/// largest-force element's outward normal (0 on a flat sensor). No element in contact:
/// no contact. Events from the array's flags: SLIP set → kSlipStarted, cleared →
/// kSlipEnded, OVER set → kOver, contact (any element in contact) made or broken.
///
/// Ports: in `forces` (OpticalForces, queue); out `contacts` (ContactSet), `events`
/// (TactileEvent).

#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/tactile/contact_events.h"
#include "stages/tactile/optical_sensor.h"
#include "stages/tactile/optical_three_axis.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct OpticalContactsParams {
  OpticalSensorParams sensor;  ///< the estimator's: layout (normals) and pixel size
  double min_element_force_n = 0.03;

  template <class V>
  void Visit(V& v) {
    sensor.Visit(v);
    v("min_element_force_n", min_element_force_n,
      "an element counts toward the contact from this normal force (its spot, not noise)")
        .Positive();
  }
};

/// A frame's events: at most one of contact made / broken, one of slip started / ended,
/// and kOver.
using OpticalContactEventBuffer = TactileEventBuffer<3>;

/// The pure conversion.
class OpticalContactBuilder {
 public:
  explicit OpticalContactBuilder(const OpticalContactsParams& p);
  /// Replaces `events` with this frame's events, in order.
  void Update(const OpticalForces& in, ContactSet& out, OpticalContactEventBuffer& events);

 private:
  OpticalContactsParams p_;
  OpticalLayout layout_;
  std::uint32_t last_flags_ = 0;
  bool last_contact_ = false;
};

class OpticalContacts final : public StageOf<OpticalContacts> {
 public:
  using Params = OpticalContactsParams;
  static constexpr std::string_view kKind = "OpticalContacts";
  static constexpr std::string_view kDoc =
      "optical sensor forces and flags as a ContactSet and TactileEvents (for GraspSupervisor)";

  explicit OpticalContacts(const Params& p);
  void Process() override;

  InputPort<OpticalForces> forces{*this, "forces"};
  OutputPort<ContactSet> contacts{*this, "contacts"};
  OutputPort<TactileEvent> events{*this, "events"};

 private:
  OpticalContactBuilder builder_;
  Message<OpticalForces> in_;
  ContactSet out_;
  OpticalContactEventBuffer events_;
};

}  // namespace vtp
