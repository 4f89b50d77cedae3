"""A bin task end to end (seeds 001 and 003): boxes dropped into a bin on a bench, each picked
highest first, checked with the pressure sensor and laid in the grid beside the bin, long
side along the columns; scored from ground truth by the bin scorer."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import yaml

from top_app.cli import main
from top_app.missions.loader import load_yaml

MISSION = Path(__file__).resolve().parents[2] / "missions" / "bin_pick.yaml"


def test_two_boxes_from_the_bin_lie_in_their_cells(tmp_path):
    data = copy.deepcopy(load_yaml(MISSION))
    data["world"]["bins"][0]["fill"] = [{"type": "box", "count": 2}]
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    report_path = tmp_path / "report.json"
    code = main(["run", str(path), "--no-record", "--report", str(report_path), "--quiet"])
    report = json.loads(report_path.read_text())
    assert code == 0, report["tasks"]
    (task,) = report["tasks"]
    assert task["kind"] == "bin" and task["outcome"] == "succeeded"
    score = task["score"]
    assert score["picked"] >= 2 and score["placed"] == 2 and score["collision"] == 1
    assert score["left_in_bin"] == 0
    placements = task["truth"]["placements"]
    cells = [p["cell"] for p in placements]
    assert cells[0] == 0 and len(set(cells)) == 2  # a cell with no plan may be passed over
    assert all(p["where"] == "on_table" and p["error_m"] < 0.03 for p in placements)
    # the long side along the columns where the top was seen whole (a box in the near wall's
    # shadow can come out 40 degrees off: docs/bin-picking.md)
    assert score["within_5_deg"] >= 1
    states = [t["state"].rsplit("/", 1)[-1] for t in report["transitions"]]
    for state in ("LOOK_INTO_BIN", "PICK_FROM_BIN", "CHECK_BIN_PICK", "PLACE_ON_TABLE"):
        assert state in states
    # the robot's record: every look, pick and placement, and the last look empty
    robot = task["robot"]
    assert robot["placed"] == 2 and robot["last_look"]["outcome"] == "empty"
