"""Seed 002's fixture: a bolt let down shank first into a hole stands in it on its head and
fills that hole; one lying on the block, or leaning on a hole's edge, fills none; and a
fixture that does not stand wholly on its table is refused with exit 2 naming its key."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pybullet as p
import yaml

from top_app.cli import main
from top_app.missions.loader import load_mission
from top_app.scoring.fixture import filled_holes
from top_app.sim.object_catalog import load_object
from top_app.sim.simulation import Simulation
from top_app.sim.world_builder import build_world

FIXTURE = {"name": "fixture", "on": "bench", "at": [0.0, -0.1], "yaw_deg": 20}


def _mission(tmp_path: Path, fixture: dict) -> Path:
    data = {
        "name": "fixture-world",
        "map": {"waypoints": {"start": {"x": 0.0, "y": 0.0}}, "start": "start",
                "viewpoints": ["start"]},
        "world": {"tables": [{"name": "bench", "x": 0.8, "y": 0.0, "size": [0.5, 0.8, 0.5]}],
                  "fixtures": [fixture]},
    }  # fmt: skip
    path = tmp_path / "fixture.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_a_bolt_let_into_a_hole_stands_in_it_and_one_lying_on_the_block_fills_none(tmp_path):
    path = _mission(tmp_path, FIXTURE)
    with Simulation(seed=1) as sim:
        build_world(sim, load_mission(path).spec, path)
        body = sim.bodies["fixture"]
        spec, frame = body.spec, body.info["frame"]
        top = spec.block_size()[2]
        holes = spec.hole_centres()
        ids = {}

        def bolt(name, local, turn):
            at = frame.apply(np.asarray(local, float))
            quat = (frame.rotation * turn).as_quat().tolist()
            ids[name] = load_object(sim.client, "bolt", at.tolist(), quat)

        from scipy.spatial.transform import Rotation

        upright = Rotation.identity()  # head up, the shank down its axis
        bolt("in_5", [*holes[5], top + 0.004], upright)  # its head's underside 1.5 mm up
        bolt("lying", [0.0, 0.0, top + 0.006], Rotation.from_euler("y", math.pi / 2))
        bolt("off", [holes[10][0] + 0.006, holes[10][1], top + 0.025], upright)  # on an edge
        for _ in range(480):
            p.stepSimulation(physicsClientId=sim.client)

        def pose(name):
            pos, quat = p.getBasePositionAndOrientation(ids[name], physicsClientId=sim.client)
            return np.array(pos), np.array(quat)

        truth = SimpleNamespace(sim=sim, pose=pose)
        assert filled_holes(truth, "fixture", ["in_5", "lying", "off"]) == {5: "in_5"}
        seated = frame.rotation.inv().apply(pose("in_5")[0] - frame.position)
        assert abs(seated[2] - (top + 0.0025)) < 0.001  # resting on its head
        assert len(holes) == 16


def test_a_fixture_off_its_table_is_refused_naming_its_key(tmp_path, capsys):
    path = _mission(tmp_path, {**FIXTURE, "at": [0.0, 0.35]})
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "world.fixtures[0].at" in err and "does not stand wholly on 'bench'" in err
