# The default mission (what `make demo` runs): pick the ID card from the desk and lay it into
# the storage box marked with ArUco marker 7.
name: card-to-box
seed: 0
map: ../maps/lab.yaml
world:
  tables:
    - {name: desk, x: 0.60, y: 0.0, yaw_deg: 0, size: [0.4, 0.8, 0.72]}
  storage_box: {x: 0.0, y: 1.55, yaw_deg: 90, size: [0.3, 0.25, 0.2], marker_id: 7}
  objects:
    - {type: card, on: desk, at: [-0.05, 0.05], yaw_deg: 90, side: front}
faults: {controller_failure_rate: 0.0}
settings: {planner: informed-RRTstar, planning_time_s: 1.0, planning_attempts: 1,
           detection_threshold: 0.5, approach_offset_m: 0.10}
tasks:
  - {pick: card, then: lay_down}
