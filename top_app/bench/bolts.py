"""Seed 002's bolts on the work table: the classical method beside the bolt detector.

Both run on the held-out work-table renders (``top dataset --scenes work_table --split
heldout``), as the robot would on its scan: the classical one on the background difference
against the bare table's picture the data set keeps (``table_regions``, then
``bolt_on_table`` per region, its axis on the plane of a lying bolt's axis as the CNN's), the
CNN on the frame alone (``models/detector_bolts/``, then
``bolts_from_detections``). The data set's ground truth (each bolt's head centre, axis, the
bolts it touches) scores what each reports:

- a reported bolt is matched to the true bolt whose axis (head centre to shank tip, on the
  table) passes nearest its head, within ``MATCH_M``, one to one;
- **single bolts found**: the share of the lying, wholly seen bolts that touch no other bolt
  matched by a report (recall);
- **false singles on touching bolts**: reports matched to a bolt touching another whose head
  is more than ``GOOD_HEAD_M`` or whose angle is more than ``GOOD_ANGLE_DEG`` off, per touching
  bolt (the seed's failure: two bolts taken for one); the right ones are counted too;
- **head-centre error** (mm, on the table) and **angle error** (degrees, head to shank) of
  the matched single bolts: median, 90th percentile, share within 5 degrees.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from top_app.perception.work_table.bolt_detections import bolts_from_detections
from top_app.perception.work_table.bolts import BoltOnTable, bolt_on_table
from top_app.perception.work_table.regions import table_regions
from top_app.robot.part_models import part_model
from top_app.robot.types import CameraFrame, CameraInfo, Pose

MATCH_M = 0.006
GOOD_HEAD_M = 0.005
GOOD_ANGLE_DEG = 10.0
LYING_DEG = 30.0  # a bolt's axis within this of level lies on the table
QUICK_IMAGES = 12
#: the classical method; the CNN with seed 002's angle (head box centre to bolt box
#: centre); the CNN with the angle from the bolt's silhouette in its box (``frame_axis``)
METHODS = ("classical", "cnn", "cnn_axis")


def _frame(record: dict[str, Any], rgb: np.ndarray) -> CameraFrame:
    cam = record["camera"]
    info = CameraInfo(rgb.shape[1], rgb.shape[0], cam["fx"], cam["fy"], cam["cx"], cam["cy"],
                      near=0.01, far=2.0)  # fmt: skip
    pose = Pose(np.array(cam["position"]), np.array(cam["quaternion_xyzw"]))
    return CameraFrame(rgb, None, info, pose, 0.0)


def _read(data: Path, name: str) -> np.ndarray:
    bgr = cv2.imread(str(data / name), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(f"{data / name}: unreadable image")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _segment_distance(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip(np.dot(point - a, ab) / max(float(np.dot(ab, ab)), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(point - (a + t * ab)))


def _truth(anns: list[dict[str, Any]], length_m: float, head_h_m: float) -> list[dict[str, Any]]:
    """The image's bolts: head centre and yaw on the table, whether each is scored."""
    out = []
    for a in anns:
        if "axis" not in a:
            continue  # a head's annotation
        head = np.array(a["position"][:2])
        axis = np.array(a["axis"][:2])
        yaw = math.atan2(axis[1], axis[0])
        direction = np.array([math.cos(yaw), math.sin(yaw)])
        lying = abs(a["tilt_deg"]) <= LYING_DEG
        out.append({
            "head": head,
            "tip": head + direction * (length_m - head_h_m / 2),
            "yaw": yaw,
            "touching": bool(a["touching"]),
            "scored": bool(a["in_frame"]) and lying,
        })  # fmt: skip
    return out


def _match(found: list[BoltOnTable], truth: list[dict[str, Any]]) -> list[tuple[int, int]]:
    """(report, bolt) pairs, nearest first, one to one, within ``MATCH_M``."""
    pairs = sorted(
        (_segment_distance(np.array(b.head), t["head"], t["tip"]), i, j)
        for i, b in enumerate(found)
        for j, t in enumerate(truth)
    )
    used_i: set[int] = set()
    used_j: set[int] = set()
    out = []
    for d, i, j in pairs:
        if d > MATCH_M or i in used_i or j in used_j:
            continue
        used_i.add(i)
        used_j.add(j)
        out.append((i, j))
    return out


class _Tally:
    """One method's counts and errors over the images."""

    def __init__(self) -> None:
        self.singles = self.singles_found = self.touching = 0
        self.touching_right = self.touching_wrong = self.unmatched = self.refused = 0
        self.head_mm: list[float] = []
        self.angle_deg: list[float] = []
        self.ms: list[float] = []

    def add(self, found: list[BoltOnTable], truth: list[dict[str, Any]]) -> None:
        self.singles += sum(t["scored"] and not t["touching"] for t in truth)
        self.touching += sum(t["scored"] and t["touching"] for t in truth)
        matched = _match(found, truth)
        self.unmatched += len(found) - len(matched)
        for i, j in matched:
            t, b = truth[j], found[i]
            head_mm = 1e3 * float(np.linalg.norm(np.array(b.head) - t["head"]))
            angle = abs(math.degrees(math.remainder(b.yaw - t["yaw"], 2 * math.pi)))
            if not t["scored"]:
                continue
            if t["touching"]:
                good = head_mm <= 1e3 * GOOD_HEAD_M and angle <= GOOD_ANGLE_DEG
                self.touching_right += good
                self.touching_wrong += not good
                continue
            self.singles_found += 1
            self.head_mm.append(head_mm)
            self.angle_deg.append(angle)

    def summary(self) -> dict[str, Any]:
        def pct(values: list[float], q: float) -> float | None:
            return round(float(np.percentile(values, q)), 2) if values else None

        n = len(self.angle_deg)
        return {
            "single_bolts": self.singles,
            "single_bolts_found": self.singles_found,
            "recall": round(self.singles_found / self.singles, 4) if self.singles else None,
            "touching_bolts": self.touching,
            "false_singles_on_touching": self.touching_wrong,
            "false_single_rate": round(self.touching_wrong / self.touching, 4)
            if self.touching
            else None,
            "right_singles_on_touching": self.touching_right,
            "reports_matching_no_bolt": self.unmatched,
            "refused": self.refused,
            "head_error_mm": {"median": pct(self.head_mm, 50), "p90": pct(self.head_mm, 90)},
            "angle_error_deg": {
                "median": pct(self.angle_deg, 50),
                "p90": pct(self.angle_deg, 90),
                "within_5": round(sum(a <= 5.0 for a in self.angle_deg) / n, 4) if n else None,
            },
            "ms_per_frame": round(float(np.median(self.ms)), 2) if self.ms else None,
        }


def compare(data: Path, model_dir: Path | None = None, images: int | None = None,
            threshold: float = 0.5) -> dict[str, Any]:  # fmt: skip
    """Both methods on the first ``images`` (all by default) of a held-out work-table set."""
    from top_app.perception.detector.infer import MODEL_DIR, Detector

    bolt = part_model("bolt")
    length_m, head_h_m, axis_h = bolt.length_m, bolt.head_h_m, bolt.lying_height_m / 2
    detector = Detector(model_dir or MODEL_DIR.parent / "detector_bolts")
    coco = json.loads((data / "annotations.json").read_text(encoding="utf-8"))
    by_image: dict[int, list[dict[str, Any]]] = {i["id"]: [] for i in coco["images"]}
    for a in coco["annotations"]:
        by_image[a["image_id"]].append(a)
    tallies = {m: _Tally() for m in METHODS}
    records = sorted(coco["images"], key=lambda i: i["id"])[:images]
    for record in records:
        if "bare_file_name" not in record:
            raise ValueError(f"{data}: image {record['id']} has no bare table (--split heldout)")
        rgb, bare = _read(data, record["file_name"]), _read(data, record["bare_file_name"])
        frame, table_z = _frame(record, rgb), record["table"]["top_z"]
        truth = _truth(by_image[record["id"]], length_m, head_h_m)
        start = time.perf_counter()
        regions = table_regions(bare, rgb)
        poses = [bolt_on_table(frame, r, table_z, length_m, head_h_m, axis_h) for r in regions]
        classical = [b for b in poses if b is not None]
        tallies["classical"].ms.append(1e3 * (time.perf_counter() - start))
        tallies["classical"].refused += len(poses) - len(classical)
        start = time.perf_counter()
        detections = detector.detect(rgb, threshold)
        detected = time.perf_counter()
        for method, refine in (("cnn", False), ("cnn_axis", True)):
            begin = time.perf_counter()
            finding = bolts_from_detections(frame, detections, table_z, length_m, head_h_m,
                                            axis_h, threshold, refine_axis=refine)  # fmt: skip
            spent = (detected - start) + (time.perf_counter() - begin)
            tallies[method].ms.append(1e3 * spent)
            tallies[method].refused += finding.refused
            tallies[method].add(list(finding.bolts), truth)
        tallies["classical"].add(classical, truth)
    return {
        "images": len(records),
        "data": str(data),
        "threshold": threshold,
        **{m: t.summary() for m, t in tallies.items()},
    }


def measure(quick: bool = False) -> dict[str, Any]:
    """The comparison on the shipped held-out work-table set (its first ``QUICK_IMAGES``
    with ``quick``), regenerated deterministically where not cached."""
    from top_app.perception.detector.heldout import default_bolt_heldout

    return compare(default_bolt_heldout(), images=QUICK_IMAGES if quick else None)


def table_rows(results: dict[str, Any]) -> list[str]:
    """The comparison as a Markdown table (one column per method)."""
    columns = [results[m] for m in METHODS]

    def row(name: str, get) -> str:
        return f"| {name} | " + " | ".join(str(get(m)) for m in columns) + " |"

    return [
        "| measure | classical (background difference) | CNN, seed 002's angle (box centres) "
        "| CNN, angle from the bolt's silhouette |",
        "|---|---:|---:|---:|",
        row("single bolts found (recall)",
            lambda m: f"{m['single_bolts_found']}/{m['single_bolts']} ({m['recall']})"),
        row("false single bolts on touching bolts",
            lambda m: f"{m['false_singles_on_touching']}/{m['touching_bolts']} "
            f"({m['false_single_rate']})"),
        row("right single bolts on touching bolts",
            lambda m: f"{m['right_singles_on_touching']}/{m['touching_bolts']}"),
        row("reports matching no bolt", lambda m: m["reports_matching_no_bolt"]),
        row("regions / boxes refused as not one bolt", lambda m: m["refused"]),
        row("head-centre error, median (mm)", lambda m: m["head_error_mm"]["median"]),
        row("head-centre error, 90th percentile (mm)", lambda m: m["head_error_mm"]["p90"]),
        row("angle error, median (deg)", lambda m: m["angle_error_deg"]["median"]),
        row("angle error, 90th percentile (deg)", lambda m: m["angle_error_deg"]["p90"]),
        row("angle within 5 degrees", lambda m: m["angle_error_deg"]["within_5"]),
        row("ms per 320x240 frame", lambda m: m["ms_per_frame"]),
    ]  # fmt: skip


def markdown(results: dict[str, Any]) -> list[str]:
    return [
        "## Bolts on the work table: classical method beside the CNN (seed 002)",
        "",
        *table_rows(results),
        "",
        f"{results['images']} held-out work-table images (hand camera, 320x240); detections "
        f"at score {results['threshold']}.",
        "",
    ]
