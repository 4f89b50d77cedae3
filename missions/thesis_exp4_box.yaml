# Thesis experiment 4: the gelatin box with the spam can and the mustard bottle beside it.
name: thesis-exp4-box
seed: 4
map: ../maps/lab.yaml
world:
  tables:
    - {name: desk, x: 0.60, y: 0.0, yaw_deg: 0, size: [0.4, 0.8, 0.72]}
  objects:
    - {type: box, on: desk, at: [-0.03, 0.03], yaw_deg: 0}
    - {type: spam, on: desk, at: [-0.03, 0.16]}
    - {type: mustard, on: desk, at: [-0.02, -0.11], yaw_deg: 90}
settings: {planner: informed-RRTstar, planning_time_s: 1.0, planning_attempts: 1,
           detection_threshold: 0.5, approach_offset_m: 0.10}
tasks:
  - {pick: box, then: hold}
