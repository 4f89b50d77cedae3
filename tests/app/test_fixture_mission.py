"""Seed 002's fixture task end to end, short: bolts grabbed blind from the bin, released onto
the work table, one found lying alone there, picked by its head, let into the fixture's first
hole, and the hole scored as filled from ground truth."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import yaml

from top_app.cli import main
from top_app.missions.loader import load_yaml

MISSION = Path(__file__).resolve().parents[2] / "missions" / "fixture_bolts.yaml"


def test_a_bolt_goes_from_the_bin_into_the_fixture(tmp_path):
    data = copy.deepcopy(load_yaml(MISSION))
    data["tasks"][0]["count"] = 1
    path = tmp_path / "one.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    report_path = tmp_path / "report.json"
    code = main(["run", str(path), "--no-record", "--report", str(report_path), "--quiet"])
    report = json.loads(report_path.read_text())
    assert code == 0, report["tasks"]
    (task,) = report["tasks"]
    assert task["kind"] == "two_stage" and task["outcome"] == "succeeded"
    score, robot = task["score"], task["robot"]
    assert score["fixture"] and score["holes"] == [0] and score["in_box"] == 1
    assert robot["holes"] == [0] and robot["grasped"] >= 1
    states = [t["state"].rsplit("/", 1)[-1] for t in report["transitions"]]
    for state in (
        "GRAB_FROM_BIN",
        "RELEASE_ON_TABLE",
        "FIND_BOLT",
        "PICK_BOLT",
        "INSERT_BOLT",
        "LOOK_AT_FIXTURE",
    ):
        assert state in states
