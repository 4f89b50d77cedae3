# The thesis's lab (chapter 5): the robot starts 40 cm from a small desk (base centre to the
# desk's front edge), gazing at a point 1 m ahead and 0.3 m up in its base frame, so the whole
# desk top is in view and the arm needs the base to reach the far side. The storage box stands
# to the robot's left, the handover point behind it.
waypoints:
  start: {x: 0.0, y: 0.0, yaw_deg: 0, gaze: [1.0, 0.0, 0.3]}
  view_desk: {x: 0.0, y: 0.0, yaw_deg: 0, gaze: [1.0, 0.0, 0.3]}
  view_desk_left: {x: 0.2, y: 0.7, yaw_deg: -60, gaze: [0.8, 0.0, 0.72]}
  drop: {x: 0.0, y: 0.9, yaw_deg: 90, gaze: [0.7, 0.0, 0.2]}
  handover: {x: -0.6, y: 0.0, yaw_deg: 180, gaze: [1.0, 0.0, 1.0]}
start: start
viewpoints: [view_desk, view_desk_left]
drop_point: drop
handover_point: handover
