"""A mission changed for the worse is refused by ``top validate`` with exit 2, its message
naming the file, the key and the value, and no traceback."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path

import yaml

from top_app.cli import main
from top_app.missions.loader import load_yaml


def assert_refused(
    tmp_path: Path, capsys, mission: Path, change: Callable[[dict], object], key: str, value: str
) -> None:
    data = copy.deepcopy(load_yaml(mission))
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and key in err and value.lower() in err.lower(), err
    assert "Traceback" not in err
