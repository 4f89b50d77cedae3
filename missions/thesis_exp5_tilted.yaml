# Thesis experiment 5: the card on the desk tilted by 10 degrees (its far side higher).
name: thesis-exp5-tilted
seed: 5
map: ../maps/lab.yaml
world:
  tables:
    - {name: desk, x: 0.60, y: 0.0, yaw_deg: 0, size: [0.4, 0.8, 0.72], tilt_deg: 10}
  objects:
    - {type: card, on: desk, at: [-0.05, 0.05], yaw_deg: 90, side: front}
settings: {planner: informed-RRTstar, planning_time_s: 1.0, planning_attempts: 1,
           detection_threshold: 0.5, approach_offset_m: 0.10}
tasks:
  - {pick: card, then: hold}
