# Thesis experiment 2: the card with the spam can and the mustard bottle beside it.
name: thesis-exp2-obstacles-aside
seed: 2
map: ../maps/lab.yaml
world:
  tables:
    - {name: desk, x: 0.60, y: 0.0, yaw_deg: 0, size: [0.4, 0.8, 0.72]}
  objects:
    - {type: card, on: desk, at: [-0.05, 0.05], yaw_deg: 90, side: back}
    - {type: spam, on: desk, at: [-0.05, 0.17]}
    - {type: mustard, on: desk, at: [-0.04, -0.08], yaw_deg: 90}
settings: {planner: informed-RRTstar, planning_time_s: 1.0, planning_attempts: 1,
           detection_threshold: 0.5, approach_offset_m: 0.10}
tasks:
  - {pick: card, then: hold}
