#include "stages/supervisor/grasp_supervisor.h"

#include <algorithm>

#include "pipeline/config_error.h"
#include "pipeline/params.h"

namespace vtp {

namespace {
const GraspSupervisorStageParams& Validated(const GraspSupervisorStageParams& p) {
  ValidateParams(p);
  return p;
}
}  // namespace

GraspSupervisor::GraspSupervisor(const Params& p) : p_(Validated(p)), machine_(p) {}

void GraspSupervisor::StepAndEmit(std::int64_t t_ns) {
  if (!machine_.begun()) {
    phase_events.Emit(machine_.Begin(t_ns, servo.connected() || servo_events.connected()), t_ns);
  }
  if (const auto change = machine_.Step(t_ns, state_, command_)) phase_events.Emit(*change, t_ns);
  state.Emit(state_, t_ns);
  gripper.Emit(command_, t_ns);
}

void GraspSupervisor::Process() {
  if (const Message<ServoStatus>* s = servo.Latest()) {
    if (!servo_seen_ || s->seq != servo_seq_) {
      machine_.OnVisualConverged(s->payload.valid && s->payload.converged,
                                 s->payload.error_norm_px);
      servo_seen_ = true;
      servo_seq_ = s->seq;
    }
  }
  while (servo_events.Read(servo_event_)) {
    machine_.OnVisualConverged(servo_event_.payload.kind == ServoEvent::Kind::kConverged,
                               servo_event_.payload.error_norm_px);
  }
  std::int64_t event_origin_ns = -1;
  for (InputPort<TactileEvent>* port : {&events, &events2}) {
    while (port->Read(event_)) {
      const auto id = static_cast<std::int64_t>(event_.payload.sensor_id);
      if (id == p_.finger1_sensor_id) {
        machine_.OnTactileEvent(0, event_.payload);
      } else if (id == p_.finger2_sensor_id) {
        machine_.OnTactileEvent(1, event_.payload);
      } else {
        CountBadInput();
        continue;
      }
      event_origin_ns = std::max(event_origin_ns, event_.origin_ns);
    }
  }
  bool stepped = false;
  while (contacts1.Read(contacts1_)) {
    if (const Message<ContactSet>* m2 = contacts2.Latest()) {
      if (!contacts2_seen_ || m2->seq != contacts2_seq_) {
        if (!machine_.OnContacts(1, m2->payload)) CountBadInput();
        contacts2_seen_ = true;
        contacts2_seq_ = m2->seq;
      }
    }
    if (!machine_.OnContacts(0, contacts1_.payload)) {
      CountBadInput();
      continue;
    }
    StepAndEmit(contacts1_.origin_ns);
    stepped = true;
  }
  if (!stepped && event_origin_ns >= 0) StepAndEmit(event_origin_ns);
}

}  // namespace vtp
