"""Bins filled by physics (seeds 001 and 003): the pile lies inside the walls, touching and
stacked, the same for the same seed; and every bad bin is refused with exit 2 naming its key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
import pytest
import yaml

from top_app.cli import main
from top_app.missions.loader import load_mission
from top_app.sim.simulation import Simulation
from top_app.sim.world_builder import build_world

BIN = {
    "name": "bin_a",
    "on": "bench",
    "at": [0.02, -0.03],
    "yaw_deg": 15,
    "inner_size": [0.36, 0.26, 0.15],
    "fill": [
        {"type": "box", "count": 5},
        {"type": "card", "count": 6},
        {"type": "coin", "count": 3, "surface": "smooth"},
    ],
}


def _mission(tmp_path: Path, bins: list[dict], name: str = "bins.yaml") -> Path:
    data = {
        "name": "bin-world",
        "map": {
            "waypoints": {"start": {"x": 0.0, "y": 0.0}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {
            "tables": [{"name": "bench", "x": 1.0, "y": 0.0, "size": [0.7, 0.6, 0.45]}],
            "bins": bins,
        },
    }
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _pile(path: Path, seed: int) -> dict[str, np.ndarray]:
    """Each filled object's position in the bin's frame, and the contacts among them."""
    with Simulation(seed=seed) as sim:
        build_world(sim, load_mission(path).spec, path)
        frame = sim.bodies["bin_a"].info["frame"]
        out = {}
        ids = {}
        for body in sim.objects():
            pos, _ = p.getBasePositionAndOrientation(body.id, physicsClientId=sim.client)
            out[body.name] = frame.rotation.inv().apply(np.array(pos) - frame.position)
            ids[body.id] = body.name
        touching = {
            tuple(sorted((ids[c[1]], ids[c[2]])))
            for c in p.getContactPoints(physicsClientId=sim.client)
            if c[1] in ids and c[2] in ids
        }
        return out | {"touching": np.array(len(touching))}


def test_a_dropped_pile_lies_inside_the_walls_touching_and_stacked(tmp_path):
    path = _mission(tmp_path, [BIN])
    pile = _pile(path, seed=5)
    touching = int(pile.pop("touching"))
    assert len(pile) == 14 and {n.split("_")[2] for n in pile} == {"box", "card", "coin"}
    inner = np.array(BIN["inner_size"])
    for name, at in pile.items():  # centres inside the walls, above the floor slab, at rest
        assert (np.abs(at[:2]) < inner[:2] / 2).all(), (name, at)
        assert 0.01 < at[2] < 0.01 + inner[2], (name, at)
    heights = sorted(at[2] for at in pile.values())
    assert heights[-1] - heights[0] > 0.02  # something lies on something else
    assert touching >= 3  # a pile, not objects laid out apart
    again = _pile(path, seed=5)
    again.pop("touching")
    assert all(np.allclose(again[n], pile[n], atol=1e-9) for n in pile)  # the same seed
    other = _pile(path, seed=6)
    assert not all(np.allclose(other[n], pile[n], atol=1e-3) for n in pile if n != "touching")


@pytest.mark.parametrize(
    ("change", "key", "words"),
    [
        ({"fill": [{"type": "pebble"}]}, "world.bins[0].fill[0].type", ["pebble"]),
        ({"at": [0.3, 0.0]}, "world.bins[0].at", ["does not stand wholly on 'bench'"]),
        ({"on": "shelf"}, "world.bins[0].on", ["floor or a table", "'shelf'"]),
        ({"inner_size": [0.06, 0.05, 0.1]}, "world.bins[0].fill[0].type", ["does not fit"]),
        ({"fill": [{"type": "box", "count": 0}]}, "world.bins[0].fill[0].count", ["1"]),
        (
            {"fill": [{"type": "box", "surface": "smooth"}]},
            "world.bins[0].fill[0].surface",
            ["coins only"],
        ),
        ({"name": "bench"}, "world.bins[0].name", ["duplicate name"]),
        ({"walls": 0.02}, "world.bins[0].walls", ["walls"]),
    ],
)
def test_a_bad_bin_is_refused_with_exit_2_naming_the_key(tmp_path, capsys, change, key, words):
    path = _mission(tmp_path, [BIN | change])
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert key in err and all(w in err for w in words) and "Traceback" not in err, err


def test_two_bins_in_one_place_are_refused(tmp_path, capsys):
    second = BIN | {"name": "bin_b", "at": [0.05, 0.0], "fill": []}
    assert main(["validate", str(_mission(tmp_path, [BIN, second]))]) == 2
    assert "overlaps bin 'bin_a'" in capsys.readouterr().err
