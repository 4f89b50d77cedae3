"""The viewer layout a recording opens with, so a run is readable without arranging views.

Only a default: the viewer's "reset blueprint" returns to it, and users may rearrange freely.
The robot's collision geometry (which the URDF loader logs beside the visual geometry) is hidden.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from top_app.telemetry.paths import (
    HEAD_CAMERA,
    LOG,
    MACHINE_ACTIVE,
    MACHINE_STRUCTURE,
    ROBOT,
    WORK_TABLE_AFTER,
    WORLD,
)


def default_blueprint(robot_name: str | None) -> rrb.Blueprint:
    """3D world, head camera (and a work table's scans), suction plots, the state timeline,
    the machine and the logs."""
    overrides = {}
    if robot_name:
        overrides[f"{ROBOT}/{robot_name}/collision_geometries"] = rrb.EntityBehavior(visible=False)
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin=WORLD, name="world", overrides=overrides),
            rrb.Vertical(
                rrb.Tabs(
                    rrb.Spatial2DView(origin=HEAD_CAMERA, name="head camera"),
                    # a two-stage task's scans: the picture after a release, and (in the
                    # entity tree) the one before and their difference
                    rrb.Spatial2DView(origin=WORK_TABLE_AFTER.rsplit("/", 1)[0], name="work table"),
                ),
                rrb.TimeSeriesView(origin="suction", name="suction"),
                rrb.StateTimelineView(origin=MACHINE_ACTIVE, name="active state"),
            ),
            rrb.Vertical(
                rrb.TextDocumentView(origin=MACHINE_STRUCTURE, name="machine"),
                rrb.TextLogView(origin="/", contents=[LOG, MACHINE_ACTIVE], name="log"),
            ),
            column_shares=[3, 2, 1],
        ),
        collapse_panels=False,
    )
