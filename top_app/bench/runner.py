"""Run every bench section in one process and write ``bench.json`` and ``bench.md``.

Sections that belong to parts of TOP not built yet would be listed under ``missing`` instead of
being given made-up numbers; today every section is measured.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from top_app.bench import bolts, detector, engine, experiments, mission, planning, sim, summary

NOT_BUILT_YET: dict[str, str] = {}


def run_bench(out: Path, quick: bool) -> dict[str, Any]:
    started = time.perf_counter()
    results: dict[str, Any] = {
        "quick": quick,
        "machine": summary.machine(),
        "commit": summary.commit(),
        "engine": engine.measure(quick),
        "sim": sim.measure(quick),
        "detector": detector.measure(quick),
        "bolts": bolts.measure(quick),
        "planning": planning.measure(quick),
        "mission": mission.measure(quick),
        "experiments": experiments.measure(quick),
        "missing": NOT_BUILT_YET,
    }
    results["bench_wall_s"] = round(time.perf_counter() - started, 2)
    results["previous"] = summary.previous(out.parent, out, results["commit"])
    (out / "bench.json").write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    (out / "bench.md").write_text(to_markdown(results), encoding="utf-8")
    return results


def to_markdown(results: dict[str, Any]) -> str:
    e, s, d = results["engine"], results["sim"], results["detector"]
    verdict = "meets" if e["meets_target"] else "MISSES"
    lines = [
        "# TOP bench" + (" (quick)" if results["quick"] else ""),
        "",
        *summary.markdown(results),
        "## Engine: trivial-state transitions per second, three-level machine",
        "",
        "| variant | transitions/s |",
        "|---|---:|",
        f"| TOP engine, hook on the root (target >= {e['target_per_s']:,}: {verdict}) "
        f"| {e['transitions_per_s']:,} |",
        f"| TOP engine, no hooks | {e['transitions_per_s_no_hooks']:,} |",
        f"| plain Python loop over the same table (floor) | {e['plain_python_loop_per_s']:,} |",
        "",
        f"{e['transitions_per_execute']} transitions per execute.",
        "",
        "## Simulator: the robot and ten objects",
        "",
        "| measure | value | target |",
        "|---|---:|---:|",
        f"| physics steps/s, robot holding its pose (control, suction, bookkeeping) "
        f"| {s['steps_per_s']:,} | >= {s['targets']['steps_per_s']:,} |",
        f"| physics steps/s, stepping alone (no control loop) "
        f"| {s['steps_per_s_without_control']:,} | |",
        f"| real-time factor at {1 / 240:.4f} s steps | {s['real_time_factor']}x | |",
        f"| head camera render 640x480 (ms) | {s['render_ms_640x480']} "
        f"| <= {s['targets']['render_ms_640x480']} |",
        f"| head camera render 320x240 (ms) | {s['render_ms_320x240']} "
        f"| <= {s['targets']['render_ms_320x240']} |",
        f"| head RGB-D frame 640x480 with depth realism (ms) "
        f"| {s['head_rgbd_ms_640x480_with_depth_realism']} | |",
        "",
        "## Detector: TinyTOP beside the OpenCV baseline, held-out renders",
        "",
        "| | card mAP@0.5 | box mAP@0.5 | coin mAP@0.5 | ms per 640x480 frame |",
        "|---|---:|---:|---:|---:|",
        f"| TinyTOP | {d['map50_per_class']['card']} | {d['map50_per_class']['box']} | "
        f"{d['map50_per_class']['coin']} "
        f"| {d['ms_per_frame']} (target <= {d['target_ms']}) |",
        f"| OpenCV colour and contour | {d['baseline_map50_per_class']['card']} | "
        f"{d['baseline_map50_per_class']['box']} | {d['baseline_map50_per_class']['coin']} "
        f"| {d['baseline_ms_per_frame']} |",
        "",
        f"{d['images']} held-out images. The robot's forward pass is ONNX Runtime's; side by "
        f"side on the same frames: ONNX Runtime {d['ms_per_frame_by_backend']['onnx']} ms, "
        f"torch {d['ms_per_frame_by_backend']['torch']} ms per frame.",
        "",
        *bolts.markdown(results["bolts"]),
        *planning.markdown(results["planning"]),
        *mission.markdown(results["mission"]),
        *experiments.markdown(results["experiments"]),
    ]
    if results["missing"]:
        lines += ["## Not measured yet", ""]
        lines += [f"- {name}: {what}" for name, what in results["missing"].items()]
    return "\n".join(lines) + "\n"
