"""The sub-commands of ``top``. Each imports its heavy dependencies only when it runs, so
``top --help`` stays instant."""

from top_app.commands.bench import bench
from top_app.commands.calibrate import calibrate_parts
from top_app.commands.common import MACHINES, BadInput
from top_app.commands.demo import demo
from top_app.commands.detector import dataset, eval_detector, train_detector
from top_app.commands.experiments import experiments
from top_app.commands.graph import graph
from top_app.commands.menu import menu
from top_app.commands.run import run, validate
from top_app.commands.scene import scene
from top_app.commands.tour import tour

__all__ = [
    "MACHINES",
    "BadInput",
    "bench",
    "calibrate_parts",
    "dataset",
    "demo",
    "eval_detector",
    "experiments",
    "graph",
    "menu",
    "run",
    "scene",
    "tour",
    "train_detector",
    "validate",
]
