# Seed 002's two-stage picking of bolts into a fixture: sixty M5 cylinder-head bolts in a bin,
# whose depth the camera mostly loses; the magnet grabs a few blind (at a force that comes up
# with two to five) and sweeps them off onto the work table; the hand camera finds each bolt
# lying alone there, its head told from its shank, and the magnet, at a force for one bolt,
# takes it by the head, lets it down into the next free hole of the fixture (located by the
# marker on its post) until the wrist feels the head seat, searching round the hole by touch
# where the tip met the block, and moves away at an angle so the remanence lets go; a scan
# between bolts, another grab when no single bolt is left, until all 16 holes hold a bolt.
name: fixture_bolts
seed: 2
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
        - {type: bolt, count: 60}
  fixtures:
    - {name: fixture, on: bench, at: [-0.1, -0.3], holes: [4, 4], marker_id: 5}
tasks:
  - pick_from: bin_a
    stand_at: at_bench
    count: 16
    two_stage:
      table: bench
      stand_at: at_bench
      release_at: [0.62, -0.03]
      release_height_m: 0.1
      sweep_m: 0.15
      grab_force_n: 1.5
      fixture: fixture
