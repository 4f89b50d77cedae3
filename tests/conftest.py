"""The suite imports the application first, so its process-wide settings (OpenMP's spin
count, see ``top_app/__init__.py``) are in place before any test module imports torch.

The suite runs in two xdist workers (``--dist loadfile``): each module's tests stay in one
worker, so a module-scoped fixture is built once. Each worker runs torch on one thread: two
workers on two cores, each with two threads, spend their time waiting for each other."""

import os

if os.environ.get("PYTEST_XDIST_WORKER"):  # two workers on two cores: one thread each
    os.environ.setdefault("OMP_NUM_THREADS", "1")

import top_app  # noqa: F401

#: the longest modules start first, so neither worker is left with one at the end
LONGEST_FIRST = (
    "tests/perception/test_detector.py",
    "tests/app/test_room_missions.py",
    "tests/experiments/test_run.py",
    "tests/app/test_determinism.py",
)


def pytest_collection_modifyitems(items: list) -> None:
    items.sort(key=lambda item: not item.nodeid.startswith(LONGEST_FIRST))
