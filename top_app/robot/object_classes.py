"""The object classes the robot's detector names, in its class-id order: TOP's three, then
seed 001's bin objects. One list for the data set that labels them, the detector that learns
them and the telemetry that colours them (it may import only the robot layer)."""

from __future__ import annotations

DETECTOR_CLASSES = (
    "card",
    "box",
    "coin",
    "sauce_ketchup",
    "sauce_egg",
    "sauce_pepper",
    "cracker_saltine",
    "cracker_cheese",
    "cracker_wheat",
    "workpiece",
    "pushpin",
)
#: the bolt detector's classes on the work table (seed 002's CNN: the whole bolt, and its
#: head), in class-id order
WORK_TABLE_CLASSES = ("bolt", "bolt_head")
