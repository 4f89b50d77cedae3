"""Seed 000's calibration of the single part's area: a few drops of a nut give the area the
shipped file holds (its mean of twenty drops), the file is what the command writes, and a
calibration of too few drops is refused."""

from __future__ import annotations

import pytest

from top_app.cli import main
from top_app.experiments.single_areas import calibrate
from top_app.robot.part_models import part_model


def test_a_few_drops_of_a_nut_learn_the_shipped_single_area():
    model = calibrate("nut", trials=4)
    assert model.unit == "m2" and model.n_samples >= 3
    assert model.mean == pytest.approx(part_model("nut").single_area_m2, rel=0.15)


def test_too_few_drops_is_exit_2(capsys):
    assert main(["calibrate-parts", "--trials", "2"]) == 2
    assert "--trials" in capsys.readouterr().err
