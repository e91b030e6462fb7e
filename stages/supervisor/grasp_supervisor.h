#pragma once
/// @file
/// GraspSupervisor: the phase machine of grasp_phase_machine.h as a stage. It follows the
/// two fingers' contacts, the tactile events (ShearSlip: SLIP, OVER; ContactFeatures:
/// contact made/broken) and the image servo's convergence, and publishes the fusion state
/// (phase and the projectors P_tact, P_vis that TwistFusion applies), the gripper
/// command of the grasping paper's primitives, and every phase change as an event.
///
/// Each `contacts1` message is one control step at its origin time: the newest
/// `contacts2` is sampled (latest: finger 2 may run at another rate), tactile events and
/// servo messages that arrived first are applied before it. Events that arrive with no
/// contacts1 message still drive one step (at the last event's origin time), so a
/// phase change does not wait for the next frame. Events are assigned to fingers by
/// sensor_id (finger1_sensor_id, finger2_sensor_id); another id, a malformed ContactSet
/// (count out of range, a non-finite force or φ) is counted as bad input and skipped.
/// With neither servo input connected, the machine starts in make contact.
///
/// Ports: in `contacts1` (ContactSet, queue), `contacts2` (ContactSet, latest),
/// `events`, `events2` (TactileEvent, queue, optional: one per finger's ShearSlip, each
/// assigned by sensor_id), `servo` (ServoStatus, latest, optional),
/// `servo_events` (ServoEvent, queue, optional); out `state` (FusionState), `gripper`
/// (GripperCommand), `phase_events` (PhaseEvent).
///
///   supervisor:
///     kind: GraspSupervisor
///     params: {mode: grasp, desired_force_n: 1.0, force_tolerance: 0.05,
///              finger1_gain_m_s_per_n: 0.005, finger2_gain_m_s_per_n: 0.005,
///              grasp_gain_m_s_per_n: 0.005, phi_threshold_rad: 0.0175,
///              finger1_sensor_id: 0, finger2_sensor_id: 1}

#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/supervisor/grasp_phase_machine.h"
#include "stages/vision/servo_types.h"

namespace vtp {

struct GraspSupervisorStageParams : GraspSupervisorParams {
  int finger1_sensor_id = 0;
  int finger2_sensor_id = 1;

  template <class V>
  void Visit(V& v) {
    GraspSupervisorParams::Visit(v);
    v("finger1_sensor_id", finger1_sensor_id, "sensor_id of finger 1's events").NonNegative();
    v("finger2_sensor_id", finger2_sensor_id, "sensor_id of finger 2's events")
        .NonNegative()
        .Satisfies("different from finger1_sensor_id",
                   [this](int id) { return id != finger1_sensor_id; });
  }
};

class GraspSupervisor final : public StageOf<GraspSupervisor> {
 public:
  using Params = GraspSupervisorStageParams;
  static constexpr std::string_view kKind = "GraspSupervisor";
  static constexpr std::string_view kDoc =
      "grasp phase machine (approach, make contact, reorient, two-finger contact, grasp "
      "force, hold, release; or the optical flag mode): fusion state, gripper command, "
      "phase events";

  explicit GraspSupervisor(const Params& p);
  void Process() override;

  const GraspPhaseMachine& machine() const { return machine_; }

  InputPort<ContactSet> contacts1{*this, "contacts1"};
  InputPort<ContactSet> contacts2{*this, "contacts2", InputMode::kLatest};
  InputPort<TactileEvent> events{*this, "events", InputMode::kQueue, true};
  /// The second finger's ShearSlip events (one edge per input): the same handling.
  InputPort<TactileEvent> events2{*this, "events2", InputMode::kQueue, true};
  InputPort<ServoStatus> servo{*this, "servo", InputMode::kLatest, true};
  InputPort<ServoEvent> servo_events{*this, "servo_events", InputMode::kQueue, true};
  OutputPort<FusionState> state{*this, "state"};
  OutputPort<GripperCommand> gripper{*this, "gripper"};
  OutputPort<PhaseEvent> phase_events{*this, "phase_events"};

 private:
  void StepAndEmit(std::int64_t t_ns);

  Params p_;
  GraspPhaseMachine machine_;
  Message<ContactSet> contacts1_;
  Message<TactileEvent> event_;
  Message<ServoEvent> servo_event_;
  std::uint64_t contacts2_seq_ = 0;
  bool contacts2_seen_ = false;
  std::uint64_t servo_seq_ = 0;
  bool servo_seen_ = false;
  FusionState state_;
  GripperCommand command_;
};

}  // namespace vtp
