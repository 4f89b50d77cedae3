# Thesis experiment 3: the spam can in front of the card (between the robot and it); the card
# is still partly visible.
name: thesis-exp3-spam-in-front
seed: 3
map: ../maps/lab.yaml
world:
  tables:
    - {name: desk, x: 0.60, y: 0.0, yaw_deg: 0, size: [0.4, 0.8, 0.72]}
  objects:
    - {type: card, on: desk, at: [0.08, 0.0], yaw_deg: 90, side: front}
    - {type: spam, on: desk, at: [-0.1, 0.0]}
settings: {planner: informed-RRTstar, planning_time_s: 1.0, planning_attempts: 1,
           detection_threshold: 0.5, approach_offset_m: 0.10}
tasks:
  - {pick: card, then: hold}
