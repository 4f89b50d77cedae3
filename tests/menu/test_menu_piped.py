"""``top menu`` with piped standard input, and its bad-input exits (code 2)."""

from __future__ import annotations

import re

from menu_terminal import run_piped

MENU_HEADER = "TOP menu ("


def test_piped_session_finds_picks_and_reports_the_pressure_sensor():
    done = run_piped("i\nx\nf\np\ni\nq\n", "menu", "--mission", "missions/demo.yaml")
    out = done.stdout
    assert done.returncode == 0, done.stderr[-3000:]
    # the menu at the start, and again after the unknown command x
    assert out.count(MENU_HEADER) == 2
    unknown = out.index("unknown command 'x'")
    assert out.index(MENU_HEADER, unknown) > unknown
    # the first INFO, before any find
    first_info = out[: out.index("top> x")]
    assert "pressure sensor false" in first_info
    assert "last detections: none" in first_info
    # f: the card found, with its transition in robot seconds
    assert re.search(r"  FIND_OBJECT --found--> found\s+\[t=\d+\.\d\d s\]", out)
    assert re.search(r"found card at x=[-\d.]+ y=[-\d.]+ z=[-\d.]+ m", out)
    # p: picked, through its transition, holding it
    assert re.search(r"  PICK_OBJECT --picked--> picked\s+\[t=\d+\.\d\d s\]", out)
    assert "PICK_UP: picked" in out
    # the second INFO: the pressure sensor reads true, the last find and outcome are shown
    last_info = out[out.rindex("INFO\n") :]
    assert "pressure sensor true" in last_info
    assert "last detections: look 1: card" in last_info
    assert "last outcome: PICK_UP: picked" in last_info
    assert "QUIT: bye" in out


def test_end_of_input_quits_cleanly():
    done = run_piped("i\n", "menu")  # the default mission, no q: end of input quits
    assert done.returncode == 0, done.stderr[-3000:]
    assert "INFO" in done.stdout and "QUIT: bye" in done.stdout
    assert "Traceback" not in done.stderr


def test_a_missing_mission_file_exits_2_with_a_message(tmp_path):
    done = run_piped("q\n", "menu", "--mission", str(tmp_path / "nope.yaml"))
    assert done.returncode == 2
    assert "nope.yaml: file not found" in done.stderr
    assert "Traceback" not in done.stderr


def test_malformed_yaml_exits_2_with_a_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\nseed: 0\n", encoding="utf-8")
    done = run_piped("q\n", "menu", "--mission", str(bad))
    assert done.returncode == 2
    assert "malformed YAML" in done.stderr and "bad.yaml" in done.stderr
    assert "Traceback" not in done.stderr


def test_a_negative_seed_exits_2():
    done = run_piped("q\n", "menu", "--seed", "-1")
    assert done.returncode == 2
    assert "--seed must be an integer from 0 to" in done.stderr and "-1" in done.stderr


def test_a_map_that_is_not_utf8_is_refused_inside_the_map_sub_menu(tmp_path):
    """The error stays in the sub-menu: the lines after it are map commands, not main-menu
    ones (``s`` here would otherwise start the state machine)."""
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("waypoints: {caf\xe9: {x: 0, y: 0}}\n".encode("latin-1"))
    done = run_piped(f"m\nl\n{bad}\ns\n{tmp_path / 'saved.yaml'}\nb\nq\n", "menu")
    assert done.returncode == 0, done.stderr[-3000:]
    assert "not loaded:" in done.stdout and "not UTF-8" in done.stdout
    assert "FIND_OBJECT --" not in done.stdout  # no state machine ran
    assert "Traceback" not in done.stderr


def test_the_bin_commands_look_into_the_bin_and_say_when_a_mission_has_none():
    done = run_piped("o\nq\n", "menu", "--mission", "missions/bin_pick.yaml")
    assert done.returncode == 0, done.stderr[-3000:]
    assert re.search(r"LOOK_INTO_BIN: seen: \d objects", done.stdout), done.stdout[-2000:]
    assert "o  LOOK_INTO_BIN" in done.stdout  # the menu lists the bin commands
    assert re.search(r"pick point 1: \[[-\d., ]+\] score \d\.\d\d", done.stdout)
    none = run_piped("b\nq\n", "menu", "--mission", "missions/demo.yaml")
    assert none.returncode == 0 and "the mission has no bin task" in none.stdout


def test_the_work_table_scan_takes_the_background_then_counts_against_it():
    done = run_piped("w\nw\nq\n", "menu", "--mission", "missions/two_stage_nuts.yaml")
    assert done.returncode == 0, done.stderr[-3000:]
    out = done.stdout
    assert "w  SCAN_WORK_TABLE" in out and "t  TWO_STAGE_TASK" in out
    assert "SCAN_WORK_TABLE: bare: the background for the next scans" in out
    # nothing released yet: the second picture differs from the first nowhere
    assert "SCAN_WORK_TABLE: counted: 0 parts in 0 regions" in out, out[-2000:]
    none = run_piped("t\nq\n", "menu", "--mission", "missions/demo.yaml")
    assert none.returncode == 0 and "the mission has no two-stage task" in none.stdout
