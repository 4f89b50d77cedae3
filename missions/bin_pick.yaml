# Bin picking (seeds 001 and 003): gelatin boxes dropped into a shallow bin on a bench, picked
# one by one, highest first, and laid in a grid beside the bin, long side along the columns.
name: bin_pick
seed: 3
map:
  waypoints:
    at_bin: {x: 0.0, y: 0.35, yaw_deg: 0, gaze: [0.62, 0.0, 0.5]}
    at_grid: {x: 0.0, y: -0.28, yaw_deg: 0, gaze: [0.6, 0.0, 0.45]}
  start: at_bin
  viewpoints: [at_bin]
world:
  tables:
    - {name: bench, x: 0.7, y: 0.0, size: [0.5, 1.4, 0.45]}
  bins:
    - name: bin_a
      on: bench
      at: [-0.08, 0.35]
      inner_size: [0.3, 0.36, 0.1]
      fill:
        - {type: box, count: 4}
tasks:
  - pick_from: bin_a
    stand_at: at_bin
    count: all
    place_at:
      table: bench
      stand_at: at_grid
      grid: {origin: [0.56, -0.4], yaw_deg: 0, columns: 2, rows: 3, spacing_m: 0.15}
      orientation: required
