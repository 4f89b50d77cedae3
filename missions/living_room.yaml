# A room the thesis never saw, as a user would write one: a low, wide coffee table between
# the robot and the only viewpoint (the drive must go round it), two ID cards on it, one out
# of the head camera's first view and one too deep to reach from the viewpoint's side, a spam
# can beside that one, and the storage box standing with its marker turned away from the drop
# point (`top validate` says so). Both cards go into the box.
name: living-room
seed: 3
map:
  waypoints:
    start: {x: 0.0, y: 0.0, yaw_deg: 0, gaze: [1.0, 0.0, 0.5]}
    far_side: {x: -2.25, y: 0.0, yaw_deg: 0, gaze: [0.6, 0.0, 0.5]}
    drop: {x: 0.45, y: 0.9, yaw_deg: 0, gaze: [0.7, 0.0, 0.2]}
  start: start
  viewpoints: [far_side]
  drop_point: drop
world:
  tables:
    - {name: coffee_table, x: -1.5, y: 0.0, yaw_deg: 0, size: [0.6, 1.3, 0.5], texture_seed: 3}
  storage_box: {x: 1.15, y: 0.9, yaw_deg: 90, size: [0.3, 0.25, 0.2], marker_id: 7}
  objects:
    - {type: card, on: coffee_table, at: [-0.15, 0.45], yaw_deg: 30, side: front}
    - {type: card, on: coffee_table, at: [0.2, -0.35], yaw_deg: 80, side: back}
    - {type: spam, on: coffee_table, at: [0.2, -0.18], yaw_deg: 0}
tasks:
  - {pick: card, then: lay_down}
  - {pick: card, then: lay_down}
