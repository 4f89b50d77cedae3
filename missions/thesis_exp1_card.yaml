# Thesis experiment 1 (chapter 5): the ID card alone on the desk, at pattern position 1
# (vertical, near the centre). `top experiments` runs all five positions and both card sides.
name: thesis-exp1-card
seed: 1
map: ../maps/lab.yaml
world:
  tables:
    - {name: desk, x: 0.60, y: 0.0, yaw_deg: 0, size: [0.4, 0.8, 0.72]}
  objects:
    - {type: card, on: desk, at: [-0.05, 0.1], yaw_deg: 0, side: front}
settings: {planner: informed-RRTstar, planning_time_s: 1.0, planning_attempts: 1,
           detection_threshold: 0.5, approach_offset_m: 0.10}
tasks:
  - {pick: card, then: hold}
