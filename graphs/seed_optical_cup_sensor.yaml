# The optical paper's experiment with its sensor in the loop: the same cup, pours and
# supervisor as graphs/seed_optical_cup.yaml, but each finger carries the camera-read
# optical three-axis sensor (41 feelers in rings, flat, 10 mm across, at the pad's
# centre): PlantOptical renders each finger's grey image from the plant's contact
# (stages/plant/plant_optical.h) at 62.5 Hz, OpticalThreeAxis estimates per-element
# three-axis forces and the TOUCH / SLIP / OVER flags from the images alone, and
# OpticalContacts hands the supervisor one contact per finger (the elements' sum) and the
# flag changes as events. The supervisor, thresholds and re-push are unchanged.
name: seed_optical_cup_sensor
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
  left_optical:
    kind: PlantOptical
    group: loop
    params: {finger: 0, every: 4, dome_radius_px: 0, seed: 21}
  left_forces:
    kind: OpticalThreeAxis
    group: loop
    params: {sensor_id: 0, dome_radius_px: 0, contact_force_n: 0.03, touch_force_n: 0.5,
             over_force_n: 1.8, dr_m: 2.0e-5}
  left_contacts:
    kind: OpticalContacts
    group: loop
    params: {dome_radius_px: 0}
  right_optical:
    kind: PlantOptical
    group: loop
    params: {finger: 1, every: 4, dome_radius_px: 0, seed: 22}
  right_forces:
    kind: OpticalThreeAxis
    group: loop
    params: {sensor_id: 1, dome_radius_px: 0, contact_force_n: 0.03, touch_force_n: 0.5,
             over_force_n: 1.8, dr_m: 2.0e-5}
  right_contacts:
    kind: OpticalContacts
    group: loop
    params: {dome_radius_px: 0}
  supervisor:
    kind: GraspSupervisor
    group: loop
    params: {mode: optical, touch_force_n: 0.5, over_force_n: 1.8, search_speed_m_s: 0.005,
             move_speed_m_s: 0.002, repush_speed_m_s: 0.01, repush_s: 0.1,
             finger1_sensor_id: 0, finger2_sensor_id: 1}
record:                    # for `vtpipe plot runs/seed_optical_cup_sensor.vtlog --out runs/seed_optical_cup_sensor`
  path: runs/seed_optical_cup_sensor.vtlog
  streams: [plant.truth, supervisor.phase_events, supervisor.gripper, left_contacts.contacts, right_contacts.contacts, left_contacts.events, right_contacts.events, left_forces.forces]
connections:
  - {from: plant.truth, to: left_optical.truth, capacity: 64, overflow: block}
  - {from: left_optical.images, to: left_forces.images, capacity: 4, overflow: block}
  - {from: left_forces.forces, to: left_contacts.forces, capacity: 8, overflow: block}
  - {from: plant.truth, to: right_optical.truth, capacity: 64, overflow: block}
  - {from: right_optical.images, to: right_forces.images, capacity: 4, overflow: block}
  - {from: right_forces.forces, to: right_contacts.forces, capacity: 8, overflow: block}
  - {from: left_contacts.contacts, to: supervisor.contacts1, capacity: 64, overflow: block}
  - {from: right_contacts.contacts, to: supervisor.contacts2, capacity: 8, overflow: drop_oldest}
  - {from: left_contacts.events, to: supervisor.events, capacity: 64, overflow: block}
  - {from: right_contacts.events, to: supervisor.events2, capacity: 64, overflow: block}
  - {from: plant.truth, to: lift.truth, capacity: 64, overflow: block}
  - {from: lift.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
  - {from: supervisor.gripper, to: plant.grasp, capacity: 8, overflow: drop_oldest}
