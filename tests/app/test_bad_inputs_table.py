"""Bad input and bad output paths, as a table: each row a command line, the exit code and the
words its message must contain. Every row is refused before any work starts (a mission that
ran for half a minute and then lost its report is the failure this guards against), with
exit 2 and no traceback; nothing is left behind in the folder the row names."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from top_app.cli import main
from top_app.missions.loader import MAX_FILE_BYTES, load_yaml

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "missions" / "demo.yaml"


def _mission(tmp: Path, name: str, change=None) -> str:
    data = load_yaml(DEMO)
    data["map"] = str(DEMO.parent / data["map"])
    if change is not None:
        change(data)
    path = tmp / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def _files(tmp: Path) -> dict[str, str]:
    """The files the rows refer to, made in ``tmp``."""
    (tmp / "a_folder").mkdir()
    (tmp / "a_file").write_text("x")
    (tmp / "latin1.yaml").write_bytes("name: caf\xe9\n".encode("latin-1"))
    (tmp / "binary.yaml").write_bytes(bytes(range(256)) * 8)
    os.symlink(tmp / "loop_b", tmp / "loop_a")
    os.symlink(tmp / "loop_a", tmp / "loop_b")
    with (tmp / "huge.yaml").open("w") as f:
        f.write("name: huge\n" + ("# " + "y" * 98 + "\n") * (MAX_FILE_BYTES // 100 + 1))
    (tmp / "data").mkdir()
    (tmp / "data" / "annotations.json").write_text('{"images": [')
    (tmp / "empty").mkdir()
    (tmp / "empty" / "annotations.json").write_text(
        '{"images": [], "annotations": [], "categories": []}'
    )
    return {
        "ok": _mission(tmp, "ok.yaml"),
        "no_tasks": _mission(tmp, "no_tasks.yaml", lambda m: m.update(tasks=[])),
        "big_seed": _mission(tmp, "big_seed.yaml", lambda m: m.update(seed=2**64)),
        "far": _mission(tmp, "far.yaml", lambda m: m["world"]["tables"][0].update(x=1e308)),
        "vast": _mission(
            tmp, "vast.yaml", lambda m: m["world"]["tables"][0].update(size=[1e308, 1, 1])
        ),
        "map_latin1": _mission(tmp, "map_latin1.yaml", lambda m: m.update(map="latin1.yaml")),
        "map_loop": _mission(tmp, "map_loop.yaml", lambda m: m.update(map="loop_a")),
    }


# (id, command line with {names} from _files and {tmp}, the words the message must contain)
ROWS = [
    ("report is a folder", "run {ok} --report {tmp}/a_folder", ["--report", "is a folder"]),
    ("report below a file", "run {ok} --report {tmp}/a_file/r.json", ["a_file is a file"]),
    ("out is a file", "run {ok} --out {tmp}/a_file", ["--out", "not a folder"]),
    ("record is a folder", "run {ok} --record {tmp}/a_folder", ["--record", "is a folder"]),
    ("report = record", "run {ok} --report {tmp}/x --record {tmp}/x", ["the same file"]),
    ("connect malformed", "run {ok} --connect viewer --no-record", ["--connect", "HOST:PORT"]),
    ("seed too big", "run {ok} --seed 18446744073709551616", ["--seed", "4294967295"]),
    ("demo out is a file", "demo --out {tmp}/a_file", ["--out", "not a folder"]),
    ("tour out is a file", "tour --out {tmp}/a_file", ["--out", "not a folder"]),
    ("scene out is a file", "scene {ok} --out {tmp}/a_file", ["--out", "not a folder"]),
    ("graph out is a folder", "graph --out {tmp}/a_folder", ["--out", "is a folder"]),
    (
        "experiments out is a file",
        "experiments --only exp1_card --out {tmp}/a_file",
        ["--out", "not a folder"],
    ),
    ("dataset out is a file", "dataset --out {tmp}/a_file --images 1", ["not a folder"]),
    ("address without ray", "experiments --address auto", ["--address auto", "--backend ray"]),
    ("dataset no workers", "dataset --out {tmp}/d --images 1 --workers 0", ["--workers", "0"]),
    ("eval json is a folder", "eval-detector --json {tmp}/a_folder", ["--json", "is a folder"]),
    ("eval no model", "eval-detector --model {tmp}/nothing", ["--model", "no such folder"]),
    ("eval empty data", "eval-detector --data {tmp}/empty", ["annotations.json", "no images"]),
    ("train bad json", "train-detector --data {tmp}/data", ["malformed JSON", "line 1"]),
    ("train no data", "train-detector --data {tmp}/a_folder", ["no annotations.json"]),
    ("not UTF-8", "run {tmp}/latin1.yaml", ["latin1.yaml", "not UTF-8", "0xe9"]),
    ("binary", "validate {tmp}/binary.yaml", ["binary.yaml", "binary data"]),
    ("map not UTF-8", "run {map_latin1}", ["latin1.yaml", "not UTF-8"]),
    ("map symlink loop", "validate {map_loop}", ["loop_a", "symbolic links"]),
    ("mission symlink loop", "run {tmp}/loop_a", ["loop_a", "symbolic links"]),
    ("too large", "validate {tmp}/huge.yaml", ["huge.yaml", "MB limit"]),
    ("seed in file", "validate {big_seed}", ["big_seed.yaml", "seed", "4294967295"]),
    ("far table", "validate {far}", ["far.yaml", "world.tables[0].x", "100"]),
    ("vast table", "validate {vast}", ["vast.yaml", "world.tables[0].size[0]", "10"]),
    ("missing file", "run {tmp}/nope.yaml", ["nope.yaml", "file not found"]),
]


@pytest.mark.parametrize(("what", "line", "words"), ROWS, ids=[r[0] for r in ROWS])
def test_refused_before_any_work_with_exit_2(tmp_path, capsys, what, line, words):
    names = _files(tmp_path)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    argv = line.format(tmp=tmp_path, **names).split()
    assert main(argv) == 2, what
    err = capsys.readouterr().err
    assert "Traceback" not in err
    missing = [w for w in words if w not in err]
    assert not missing, (missing, err)
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing written


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads and writes every file")
def test_an_unreadable_mission_and_an_unwritable_folder_exit_2(tmp_path, capsys):
    names = _files(tmp_path)
    Path(names["ok"]).chmod(0)
    assert main(["validate", names["ok"]]) == 2
    assert "Permission denied" in capsys.readouterr().err
    (tmp_path / "a_folder").chmod(0o500)
    assert main(["tour", "--out", str(tmp_path / "a_folder" / "t")]) == 2
    assert "permission denied" in capsys.readouterr().err


def test_an_unreachable_viewer_is_said_once_and_the_run_goes_on(tmp_path, capsys):
    """A closed local port: one warning, the run records to its file only."""
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    from top_app.commands.run import _viewer

    class Args:
        connect = f"127.0.0.1:{port}"

    assert _viewer(Args()) is None
    err = capsys.readouterr().err
    assert err.count("warning: no viewer answers") == 1 and "\x1b[" not in err


def test_a_mission_without_tasks_is_valid_for_validate_and_run_alike(tmp_path, capsys):
    import json

    names = _files(tmp_path)
    assert main(["validate", names["no_tasks"]]) == 0
    assert "0 tasks: nothing for top run to do" in capsys.readouterr().out
    out = tmp_path / "out"
    assert main(["run", names["no_tasks"], "--out", str(out), "--no-record"]) == 0
    assert "nothing to do" in capsys.readouterr().out
    report = json.loads((out / "report.json").read_text())
    assert report["outcome"] == "succeeded" and report["tasks"] == []
