# The optical paper's experiment on the closed-loop plant: grasp a 4 g paper cup, lift it
# 2 cm, then pour 60 mL, 80 mL and 20 mL of water in at 40 s, 55 s and 70 s (each over
# 2 s). The grasp supervisor's optical mode runs the flag analyzer and velocity
# generator: SEARCH (close) → MOVE → TOUCH at F_L = 0.5 N per finger; each SLIP (the cup
# sliding down in the grasp moves its rim's contact on the arrays) re-pushes the finger
# with the largest element force inward; OVER at F_H = 1.8 N stops all closing. The cup
# wall (300 N/m) crushes at 8 mm, 2.4 N: above F_H, so a grasp that obeys F_H never
# crushes it. μ = 0.8: the full 164 g needs 1.0 N per finger.
#
# Substitution (docs/experiments.md): the plant renders its fingertips as 16×16
# pressure arrays (TactileSimModel); the optical three-axis sensor's camera image is not
# rendered from plant contacts, so slip comes from the arrays' centroid motion.
# Slip is judged against the contact's own centroid noise (ShearSlip slip_noise_k 7, the
# onset test) on a centroid weighted above the make threshold (ContactFeatures
# centroid_above_make): over plant seeds 11-21, 4 false SLIP starts against the dr rule's
# 34 (docs/experiments.md).
name: seed_optical_cup
clock: simulated
groups:
  loop: {wait: park}
stages:
  plant:
    kind: PlantSim
    group: loop
    params: {control_rate_hz: 250, object: cup, object_radius_m: 0.035,
             object_height_m: 0.1, cup_mass_kg: 0.004, cup_wall_stiffness_n_m: 300,
             cup_crush_deflection_m: 0.008, friction_coefficient: 0.8,
             added_mass_schedule: [40, 0.060, 55, 0.080, 70, 0.020], pour_s: 2,
             tool_z_m: 0.085, opening_m: 0.08, seed: 11}
  lift:
    kind: ToolScript
    group: loop
    params: {segments: [4, 0, 0, 0.01, 0, 0, 0,   6, 0, 0, 0, 0, 0, 0]}
  left_calib:
    kind: TaxelCalibration
    group: loop
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03}
  left_contacts:
    kind: ContactFeatures
    group: loop
    params: {threshold_pa: 150, noise_frames: 10, noise_k: 6, centroid_above_make: true}
  left_slip:
    kind: ShearSlip
    group: loop
    params: {slip_noise_k: 7, slip_noise_test: onset, slip_confirm_s: 0.02, touch_force_n: 0.5,
             over_force_n: 1.8}
  right_calib:
    kind: TaxelCalibration
    group: loop
    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, crosstalk_ratio: 0.03}
  right_contacts:
    kind: ContactFeatures
    group: loop
    params: {threshold_pa: 150, noise_frames: 10, noise_k: 6, centroid_above_make: true}
  right_slip:
    kind: ShearSlip
    group: loop
    params: {slip_noise_k: 7, slip_noise_test: onset, slip_confirm_s: 0.02, touch_force_n: 0.5,
             over_force_n: 1.8}
  supervisor:
    kind: GraspSupervisor
    group: loop
    params: {mode: optical, touch_force_n: 0.5, over_force_n: 1.8, search_speed_m_s: 0.005,
             move_speed_m_s: 0.002, repush_speed_m_s: 0.01, repush_s: 0.1,
             finger1_sensor_id: 0, finger2_sensor_id: 1}
record:                    # for `vtpipe plot runs/seed_optical_cup.vtlog --out runs/seed_optical_cup`
  path: runs/seed_optical_cup.vtlog
  streams: [plant.truth, supervisor.phase_events, supervisor.gripper, left_slip.contacts, right_slip.contacts, left_slip.events, right_slip.events]
connections:
  - {from: plant.tactile_left, to: left_calib.raw, capacity: 64, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64, overflow: block}
  - {from: left_contacts.contacts, to: left_slip.features, capacity: 64, overflow: block}
  - {from: plant.tactile_right, to: right_calib.raw, capacity: 64, overflow: block}
  - {from: right_calib.frames, to: right_contacts.frames, capacity: 64, overflow: block}
  - {from: right_contacts.contacts, to: right_slip.features, capacity: 64, overflow: block}
  - {from: left_slip.contacts, to: supervisor.contacts1, capacity: 64, overflow: block}
  - {from: right_slip.contacts, to: supervisor.contacts2, capacity: 8, overflow: drop_oldest}
  - {from: left_slip.events, to: supervisor.events, capacity: 64, overflow: block}
  - {from: right_slip.events, to: supervisor.events2, capacity: 64, overflow: block}
  - {from: plant.truth, to: lift.truth, capacity: 64, overflow: block}
  - {from: lift.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.gripper, to: plant.grasp, capacity: 8, overflow: drop_oldest}
