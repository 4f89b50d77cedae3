# Two-stage picking of piled shiny parts (seed 000): sixty steel nuts in a bin, whose depth
# the camera mostly loses; the magnet grabs some blind, sweeps them off onto the work table,
# the hand camera counts them from a background difference, and the magnet's path through
# regions whose counts add up takes exactly four into the returnable box.
name: two_stage_nuts
seed: 4
tool: magnet
map:
  waypoints:
    at_bench: {x: 0.15, y: 0.0, yaw_deg: 0, gaze: [0.47, 0.0, 0.5]}
  start: at_bench
  viewpoints: [at_bench]
world:
  tables:
    - {name: bench, x: 0.7, y: 0.0, size: [0.5, 1.4, 0.5]}
  bins:
    - name: bin_a
      on: bench
      at: [-0.08, 0.27]
      inner_size: [0.2, 0.24, 0.1]
      marker_id: 3
      fill:
        - {type: nut, count: 60}
    - name: returnable
      on: bench
      at: [-0.1, -0.32]
      inner_size: [0.16, 0.16, 0.08]
      marker_id: 4
tasks:
  - pick_from: bin_a
    stand_at: at_bench
    count: 4
    two_stage:
      table: bench
      stand_at: at_bench
      release_at: [0.62, -0.03]
      release_height_m: 0.1
      sweep_m: 0.15
      grab_force_n: 25
      into: returnable
