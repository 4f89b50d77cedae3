"""A two-stage task's work table as rerun archetypes: the regions of released parts with
their counts, and the magnet's path graph (seed 000's edges that keep clear of other regions).

Plain arrays in, so this module imports no perception or planning code.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import rerun as rr

from top_app.telemetry.scene import ESTIMATE_COLOUR, PLAN_COLOUR, points3

GRAPH_COLOUR = (150, 150, 150)


def region_points(centres: Any, counts: Sequence[int], radii: Any) -> rr.Points3D:
    """Each region as a disc of its area's radius at its centre, labelled with its count."""
    labels = [f"{c} part" if c == 1 else f"{c} parts" for c in counts]
    return rr.Points3D(
        points3(centres),
        radii=np.asarray(radii, float).reshape(-1),
        labels=labels,
        colors=[ESTIMATE_COLOUR],
        show_labels=True,
    )


def graph_edges(centres: Any, cost: Any) -> rr.LineStrips3D:
    """The graph's edges that are open to the magnet (finite cost), each drawn once."""
    c = points3(centres)
    cost = np.asarray(cost, float).reshape(len(c), len(c))
    i, j = np.nonzero(np.isfinite(np.triu(cost, 1)) & (np.triu(np.ones_like(cost), 1) > 0))
    return rr.LineStrips3D(
        [np.stack([c[a], c[b]]) for a, b in zip(i, j, strict=True)],
        colors=[GRAPH_COLOUR],
        radii=0.0008,
    )


def path_strip(points: Any) -> rr.LineStrips3D:
    """The path chosen through the graph, in its order."""
    return rr.LineStrips3D([points3(points)], colors=[PLAN_COLOUR], radii=0.002)
