"""Entity paths of a TOP recording, in one place so the recorder, the tests and the viewer's
blueprint agree on where everything lives.

``world`` is the map frame (z up). A camera sits at ``world/<name>`` (its pose and pinhole) with
its image, depth and detections below it, which is where rerun's 2D and 3D views look for them.
"""

from __future__ import annotations

#: the timeline every temporal entity is logged on (a duration, simulated seconds)
TIMELINE = "sim_time"

WORLD = "world"
ROBOT = "world/robot"
#: temporal joint transforms (parent and child frames as in the URDF)
ROBOT_JOINTS = "world/robot/joints"
#: the static link from ``world/robot`` to the URDF's root frame
ROBOT_ROOT = "world/robot/root"
HEAD_CAMERA_NAME = "head_camera"
HEAD_CAMERA = "world/head_camera"
HEAD_IMAGE = "world/head_camera/image"
HEAD_DEPTH = "world/head_camera/depth"
HEAD_DETECTIONS = "world/head_camera/image/detections"
HEAD_MASKS = "world/head_camera/image/detections/masks"
ESTIMATE = "world/estimate"
TABLE = "world/table"
VOXELS = "world/voxels"
BIN_PILE = "world/bin/pile"  # the pile's height map as points, coloured by segment
BIN_PICKS = "world/bin/pick_points"  # the pick points in the order they are tried
BIN_MODELS = "world/bin/models"  # the objects' registered models, as boxes
#: the work table of a two-stage task (seed 000): the pictures before and after a release
#: and their difference as flat images, the regions with their counts and the magnet's path
#: graph (the edges that keep clear of other regions) in the world
WORK_TABLE_BEFORE = "work_table/before"
WORK_TABLE_AFTER = "work_table/after"
WORK_TABLE_DIFFERENCE = "work_table/difference"
WORK_TABLE_REGIONS = "world/work_table/regions"
WORK_TABLE_GRAPH = "world/work_table/graph"
WORK_TABLE_PATH = "world/work_table/path"
PLAN = "world/plan"
CUP_TRACE = "world/cup_trace"
SUCTION_VACUUM = "suction/vacuum"
SUCTION_PRESSURE_OK = "suction/pressure_ok"
SUCTION_COMMANDED = "suction/commanded"
MACHINE_STRUCTURE = "machine/structure"
MACHINE_ACTIVE = "machine/active"
LOG = "log"

#: the paths every complete recording of a pick has (``world/plan`` has one child per plan)
ALL_PATHS = (
    ROBOT,
    HEAD_CAMERA,
    HEAD_IMAGE,
    HEAD_DEPTH,
    HEAD_DETECTIONS,
    HEAD_MASKS,
    ESTIMATE,
    TABLE,
    VOXELS,
    PLAN,
    CUP_TRACE,
    SUCTION_VACUUM,
    SUCTION_PRESSURE_OK,
    SUCTION_COMMANDED,
    MACHINE_STRUCTURE,
    MACHINE_ACTIVE,
    LOG,
)


def part(name: str) -> str:
    """``name`` checked to be one entity-path part: a slash would silently nest entities."""
    if not name or "/" in name or name.strip() != name:
        raise ValueError(f"expected one entity path part (no '/', no padding), got {name!r}")
    return name


def camera(name: str) -> str:
    """The camera's own entity: its pose in the world and its pinhole."""
    return f"{WORLD}/{part(name)}"


def camera_image(name: str) -> str:
    return f"{camera(name)}/image"


def camera_depth(name: str) -> str:
    return f"{camera(name)}/depth"


def camera_detections(name: str) -> str:
    """2D boxes of the camera's detections, drawn over its image."""
    return f"{camera_image(name)}/detections"


def camera_masks(name: str) -> str:
    """The detections' masks as one segmentation image of class ids."""
    return f"{camera_detections(name)}/masks"


def plan(name: str) -> str:
    return f"{PLAN}/{part(name)}"
