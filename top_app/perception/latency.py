"""What each perception call costs the robot: a fixed, stated latency per call (per frame).

Perception's thinking is charged to the robot's time at these constants, never at the wall
clock of the call, so the same seed gives the same robot time on any machine, busy or idle
(:mod:`top_app.robot.thinking`). How they were measured, once, on the 2-core AMD EPYC this
project runs on (2026-12-21, under a load average of 4 to 9 from other work):

* the detector: TinyTOP's latency per 640x480 frame with 2 CPU threads, 36.03 ms, from
  ``top eval-detector`` over 60 held-out images on an idle machine (``models/detector/
  MODEL_CARD.md``);
* the rest: every call during ``top run`` of ``missions/demo.yaml``, ``missions/living_room.yaml``
  and the demo with ``close_look_below_m: 0.12`` was recorded, and up to four recorded calls
  per kind were repeated 15 times each on the same inputs; the fastest repetition stands for
  an idle machine (the load slowed the medians 1.5 to 4 times), and the constant is the
  slowest such call rounded up: localisation 8.8-17.8 ms, a table fit 120-212 ms, a coverage
  mark (a table fit and the marking) 68-122 ms, the planning scene 32-278 ms (without and with
  its table fit), markers 1.5-8.6 ms, the box by its shape 7.9-9.9 ms, the close look's fix
  49.7 ms; the knee space carved from the demo's first head frame, 81.1 ms.
* a look into a bin (its height map, slices, blobs and pick points), measured the same way
  on 2026-12-23 (the fastest of 15 repetitions, with two experiment workers busy): 83 to
  275 ms on the first looks of missions/bin_pick.yaml and two random bin tries, 275 ms with
  five objects in the pile;
* an object's pose in a bin from its model (``perception.bin.model_pose``), measured the same
  way on 2026-12-23 on an idle machine: 25 to 63 ms per object on the first and a later look
  of a random bin try (two to four hypotheses each).
"""

from __future__ import annotations

from top_app.robot.thinking import Thought

#: robot seconds per call (for the detector: per frame)
LATENCY_S: dict[Thought, float] = {
    Thought.DETECTION: 0.036,
    Thought.LOCALISATION: 0.018,
    Thought.TABLE: 0.22,
    Thought.COVERAGE: 0.13,
    Thought.SCENE: 0.28,
    Thought.MARKER: 0.009,
    Thought.BOX_SHAPE: 0.010,
    Thought.CLOSE_LOOK: 0.050,
    Thought.KNEE_SPACE: 0.082,
    Thought.BIN: 0.28,
    Thought.REGISTRATION: 0.065,
}


def latency_s(kind: Thought) -> float:
    """The robot seconds one ``kind`` of perception call costs."""
    return LATENCY_S[kind]
