"""The look into a bin: its pose from the marker, the pile's height map, the top layer cut
into objects (seed 003's slices and blobs) and their pick points, in the order they are tried.

The bin's walls join the planning scene from its marker (and stay for every later motion);
the pile itself goes in as voxels, so a descent that would land the hand on a neighbour is
not planned. The order is seed 001's highest first: the objects of the topmost layer before
those under them, within a layer the best-scoring pick point (seed 003's centre and gap
scores) first; ``random`` is the baseline the experiments compare it with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from actions.bin_candidates import Candidate, ordered
from actions.bin_close_look import close_looked
from actions.box_search import locate_box
from actions.find import LIFT_MAX_M, DetectorLike
from actions.motion import MovingWorker
from actions.outcomes import BinLookOutcome
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.bin.blobs import Blob, blobs
from top_app.perception.bin.cover import covered_by
from top_app.perception.bin.detector_split import instances, split_by_detections, thin_objects
from top_app.perception.bin.height_map import BinView, HeightMap, cut_by_near_wall, height_map
from top_app.perception.bin.model_grasp import model_pick
from top_app.perception.bin.model_pose import BinCloud, ModelPose, model_pose, shaped_boxes
from top_app.perception.bin.pick_points import PickPoint, pick_points, seen_flat
from top_app.perception.bin.slices import slice_segments
from top_app.perception.detector.infer import Detection
from top_app.perception.localize import FOOTPRINT_M2, THICKNESS
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.scene import StorageBoxModel
from top_app.robot.description import ARM_LIFT
from top_app.robot.thinking import Thought
from top_app.robot.tools import SUCTION, Tool
from top_app.robot.types import CameraFrame, Pose

#: what is smaller than this seen from above is a fragment (a sliver under another object)
MIN_BLOB_M2 = 4e-4
#: or, for a tool with a smaller lip, this many times its lip's area (the nozzle: 62 mm2,
#: four fifths of a pushpin's head; the cup's 1.6 lips are more than ``MIN_BLOB_M2``)
MIN_BLOB_LIPS = 1.6


def min_blob_m2(tool: Tool) -> float:
    """The least area of an object the look keeps, for ``tool``: what its lip can seal."""
    return min(MIN_BLOB_M2, MIN_BLOB_LIPS * tool.lip_area_m2)


def sealable_footprints(tool: Tool) -> dict[str, float]:
    """The classes' footprints (m2) whose round equivalent is wider than ``tool``'s lip: the
    detector's instances of those alone are made objects where the slices see none (a
    pushpin's 10 mm head for the nozzle; none of them for the 18 mm cup)."""
    return {k: a for k, a in FOOTPRINT_M2.items() if math.sqrt(a / math.pi) > tool.rim_radius_m}


SUPPORT_LOOK_M = 0.12  # the looks at the bin's support aim this far in front of its near wall
SUPPORT_SIDE_M = 0.15  # and this far beyond its side walls
WALL_MARGIN_M = 0.012  # depth this near a wall is the wall (modelled), not an obstacle
NEAR_CENTRE_M = 0.01  # an unregistered part's points score 1/2 this far from its centre
#: a look that left more than this of the floor behind the near wall unseen may have cut the
#: objects at the shadow's edge (their tops seen in part)
HIDDEN_NEAR_M = 0.04
#: a look whose optical axis misses the bin's floor centre by more than this was blocked
GAZE_MISS_RAD = math.radians(10.0)


@dataclass(frozen=True)
class BinLookGoal:
    name: str
    model: StorageBoxModel  # the bin as the robot knows it: outer size, wall, marker
    look_at: np.ndarray | None = None  # where it is expected (map frame)
    order: str = "highest_first"
    seed: int = 0  # the random order's
    #: the top centres (map frame) of objects whose picks missed: tried after all others
    avoid: tuple[tuple[float, float, float], ...] = ()
    #: the points (map frame) of picks that missed: an object's other points first
    missed_points: tuple[tuple[float, float, float], ...] = ()


@dataclass
class BinLookResult:
    outcome: BinLookOutcome
    reason: str = ""
    pose: Pose | None = None  # the bin's centre (at half height) from its marker
    located_by: str = ""
    frame: CameraFrame | None = None
    heights: HeightMap | None = None
    labels: np.ndarray | None = None
    objects: list[Blob] = field(default_factory=list)
    candidates: list[Candidate] = field(default_factory=list)  # in the order to try
    exclude: list[ExcludeBox] = field(default_factory=list)  # the walls, for the scene
    #: the objects (``labels``) whose tops the near wall's shadow may have cut
    cut: frozenset[int] = frozenset()

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "bin": None if self.pose is None else [round(float(v), 4) for v in self.pose.position],
            "located_by": self.located_by,
            "objects": len(self.objects),
            "candidates": [c.summary() for c in self.candidates[:5]],
        }


def off_axis(frame: CameraFrame, point: np.ndarray) -> float:
    """The angle (rad) between ``frame``'s optical axis and the ray to ``point`` (map frame)."""
    ray = np.asarray(point, float) - np.asarray(frame.pose.position, float)
    axis = frame.pose.rotation.as_matrix()[:, 2]
    return float(np.arccos(np.clip(axis @ ray / max(float(np.linalg.norm(ray)), 1e-9), -1, 1)))


def bin_view(model: StorageBoxModel, pose: Pose) -> BinView:
    """The bin's inner floor (its centre, z up) and inside size, from its located centre."""
    lx, ly, h = model.size
    w = model.wall_m
    up = pose.rotation.as_matrix()[:, 2]
    floor = Pose(pose.position - (h / 2 - w) * up, pose.quaternion.copy())
    return BinView(floor, (lx - 2 * w, ly - 2 * w, h - w))


def wall_regions(model: StorageBoxModel, pose: Pose) -> list[ExcludeBox]:
    """The bin's floor and walls as regions the voxels leave out (they are modelled)."""
    return [
        ExcludeBox(centre, half, pose.heading, WALL_MARGIN_M)
        for centre, half, _ in model.walls(pose)
    ]


def support_points(model: StorageBoxModel, pose: Pose) -> list[np.ndarray]:
    """Where the bin's support (a bench, the floor) shows in front of its near (-x) wall:
    beyond either side wall, where the arm folds past the bin, then in the middle (the head
    ends facing the bin)."""
    heading = np.array([math.cos(pose.heading), math.sin(pose.heading), 0.0])
    side = np.array([-heading[1], heading[0], 0.0])
    middle = pose.position - (model.size[0] / 2 + SUPPORT_LOOK_M) * heading
    middle[2] = pose.position[2] - model.size[2] / 2
    reach = model.size[1] / 2 + SUPPORT_SIDE_M
    return [middle + reach * side, middle - reach * side, middle]


def _size(blob: Blob) -> tuple[float, float, float]:
    """The object's length, width (its top face's rectangle where it has one, else the
    silhouette's axes) and its top's height above the floor."""
    length, width = blob.face_m if blob.face_m is not None else (blob.major_m, blob.minor_m)
    return (length, width, blob.top_m)


def _candidate(
    pp: PickPoint,
    blob: Blob,
    model: ModelPose | None,
    heights: HeightMap,
    pose: Pose,
    cut: bool = False,
    covered_by: tuple[int, ...] = (),
) -> Candidate:
    """A pick point with its object's centre, yaw and size in the map frame: from its
    registered model where the fit was accepted, else from its blob. Where its weight hangs:
    under the model's centre, else under a masked part's outline's centre, else, for an
    object the detector named whose top the near wall's shadow did not ``cut``, under its
    top's centroid (a gelatin box whose fit was ambiguous, picked 24 mm off its centre where
    the gap to its neighbours was widest, peeled off three lifts in a row: fresh random
    bin_box try 3 of seed 53)."""
    point = heights.to_map(pp.xy, pp.z)[0]
    normal = heights.view.floor.rotation.apply(pp.normal)
    com = None
    if model is not None and model.accepted and model.centre is not None:
        centre, yaw = heights.to_map(model.centre, model.top_m)[0], model.yaw
        # as thick as the model (on a box, a box's top stands 56 mm over the floor)
        size = (*(model.face_m or _size(blob)[:2]), model.height_m)
        com = centre - normal * model.height_m / 2  # ``centre`` is its top's centre
    else:
        centre, yaw, size = heights.to_map(blob.centroid, blob.top_m)[0], blob.angle, _size(blob)
        if model is not None and model.label in THICKNESS:
            under = model.centre  # a masked part's outline's centre
            if under is None and not cut:
                under = blob.centroid
            if under is not None:
                com = heights.to_map(under, pp.z - THICKNESS[model.label] / 2)[0]
    yaw = float(math.remainder(pose.heading + yaw, math.pi))
    return Candidate(point, normal, centre, yaw, size, pp, blob, model, com, covered_by)


def _model_picks(
    points: list[PickPoint],
    models: dict[int, ModelPose],
    heights: HeightMap,
    tool: Tool = SUCTION,
) -> list[PickPoint]:
    """Each accepted part made of several boxes is picked where its model says (the face
    nearest its centre of mass) where the depth sees that face under the whole lip, not
    where the slices' region lay; an unregistered one of those classes (or one whose model's
    face the depth does not confirm) on its region's point nearest its mask's outline's
    centre (the boss's inner edge rather than its middle); the rest as they were."""
    picks: dict[int, PickPoint] = {}
    nearer: dict[int, np.ndarray] = {}  # unregistered parts: their outline's centre
    for label, m in models.items():
        boxes = shaped_boxes(m.label)
        if boxes is None:
            continue
        if m.accepted and m.pose is not None:
            got = model_pick(m.pose, boxes)
            if got is not None and seen_flat(heights, got[0][:2], float(got[0][2]), got[1], tool):
                xy, z = got[0][:2], float(got[0][2])
                picks[label] = PickPoint(label, xy, z, got[1], 1.0, 1.0, 1.0, math.inf)
                continue
        if m.centre is not None:
            nearer[label] = m.centre
    kept = []
    for pp in points:
        if pp.label in picks:
            continue
        if pp.label in nearer:  # the region's points by their distance to the part's centre
            d = float(np.linalg.norm(pp.xy - nearer[pp.label]))
            pp = replace(pp, score=1.0 / (1.0 + d / NEAR_CENTRE_M))
        kept.append(pp)
    return [*picks.values(), *kept]


class BinLookWorker(MovingWorker):
    action = "bin_look"

    def __init__(self, robot, scene, settings=None, detector: DetectorLike | None = None) -> None:
        super().__init__(robot, scene, settings)
        #: splits the slices' regions that hold several objects (None: the slices alone)
        self.detector = detector

    def _segment(
        self, frame: CameraFrame, heights: HeightMap
    ) -> tuple[np.ndarray, HeightMap, dict]:
        """The top layer's labels (the slices, split where the detector sees several
        objects in one region: flat tops side by side at one height; and a region for each
        thin object the detector sees where the slices saw none), the heights with those
        thin objects' tops, and each region's detector instance where the detector saw one."""
        labels = slice_segments(heights.heights)
        if self.detector is None or frame.rgb is None:
            return labels, heights, {}
        small = sealable_footprints(self.robot.tool)
        detections = self._detect(frame, [k for k in small if close_looked(k)])
        charge_perception(self.robot, Thought.DETECTION)
        labels = split_by_detections(labels, heights, frame, detections)
        labels, heights = thin_objects(labels, heights, frame, detections, THICKNESS, small)
        return labels, heights, instances(labels, heights, frame, detections)

    def _detect(self, frame: CameraFrame, verified: list[str]) -> list[Detection]:
        """The detector's instances over the settings' threshold, and those of the
        ``verified`` classes (the hand camera centres the tool over them and finds a phantom
        not there) over the verified threshold, as the table find takes a coin's."""
        s = self.settings
        low = s.detection_threshold
        if verified:
            low = min(low, s.verified_detection_threshold)
        found = self.detector.detect(frame.rgb, threshold=low)
        return [d for d in found if d.score >= s.detection_threshold or d.label in verified]

    def _model_poses(self, frame, heights, labels, found, seen, points) -> dict[int, ModelPose]:
        """Each classified blob's pose from its model (seed 001), accepted or not: a part
        made of several boxes from the points under its detector mask (it spans slices)."""
        if not seen:
            return {}
        cloud = BinCloud(frame, heights)
        best: dict[int, PickPoint] = {}
        for pp in points:
            if pp.label not in best or pp.score > best[pp.label].score:
                best[pp.label] = pp
        out = {}
        for b in found:
            det = seen.get(b.label)
            if det is None:
                continue
            masked = None
            if shaped_boxes(det.label) is not None and det.mask is not None:
                masked = cloud.under(frame, det.mask, heights)
            out[b.label] = model_pose(cloud, labels, b, det.label, best.get(b.label), masked)
        charge_perception(self.robot, Thought.REGISTRATION, len(out))
        return out

    def _look_at_the_support(self, model, pose, walls, ctx: GoalContext) -> None:
        """Looks at the top the bin stands on, in front of it and beside it: the bench joins
        the planning scene (a view into the bin shows little of it, and a pick's base pose
        drove into its unseen edge: random bin tries), as far as the folding arm may sweep (a
        fold carrying a box past the bin's side wall met the bench where no look had seen it:
        random bin_c try 1). The voxels of the looks add up; the last look into the bin
        replaces those over the pile."""
        for k, point in enumerate(support_points(model, pose)):
            self.robot.gaze_at(point, cancel=ctx.cancel_event)
            frame = self.robot.head_rgbd()
            if not frame.dropped:
                scene = perceive_scene(frame, exclude=walls)
                self.scene.update(scene, self.mover.q_now(), accumulate=k > 0)
                charge_perception(self.robot, Thought.SCENE)

    def run(self, goal: BinLookGoal, ctx: GoalContext) -> BinLookResult:
        robot = self.robot
        if robot.joint_state()[ARM_LIFT] > 0.0:  # the marker is read from the torso's rest
            robot.move_joints({ARM_LIFT: 0.0}, cancel=ctx.cancel_event)
        located = locate_box(robot, goal.model, goal.look_at, cancel=ctx.cancel_event)
        ctx.check_cancel()
        known = self.scene.bins.get(goal.name)
        if located is None and known is not None:
            # the bin stands where its marker put it before: a view of the marker lost to the
            # arm or the angle does not lose the bin
            located = (known[1], None, "remembered")
        if located is None:
            why = f"marker {goal.model.marker_id} not seen, nor the bin's shape"
            return BinLookResult(BinLookOutcome.BIN_NOT_FOUND, why)
        pose, _, how = located
        view = bin_view(goal.model, pose)
        walls = wall_regions(goal.model, pose)
        self.scene.set_bin(goal.name, goal.model, pose)
        self._look_at_the_support(goal.model, pose, walls, ctx)
        # from as high as the folded arm lets the head be: the near wall hides less of what
        # lies behind it, and the tops are seen less obliquely
        # turned to the bin before the torso rises: raised, the head's pan meets the folded
        # hand, and a frame taken 0.55 rad short of the bin saw none of the pile (random bin_d
        # try 2: "empty", three workpieces in it)
        robot.gaze_at(view.floor.position, cancel=ctx.cancel_event)
        robot.move_joints({ARM_LIFT: LIFT_MAX_M}, cancel=ctx.cancel_event)
        robot.gaze_at(view.floor.position, cancel=ctx.cancel_event)  # into the bin
        frame, seen_at = robot.head_rgbd(), self.mover.q_now()
        # and down again: raised, the folded hand meets the head tilted into the bin, and a
        # pick cannot start in collision
        robot.move_joints({ARM_LIFT: 0.0}, cancel=ctx.cancel_event)
        if off_axis(frame, view.floor.position) > GAZE_MISS_RAD:
            # close to the bin the raised head tilted into the folded hand and stopped short:
            # the frame saw the bench beyond the bin, and the bin was taken for empty with
            # two packets in it (fresh seed 79's random bin_a try 1); from the torso's rest
            robot.gaze_at(view.floor.position, cancel=ctx.cancel_event)
            frame, seen_at = robot.head_rgbd(), self.mover.q_now()
        result = BinLookResult(BinLookOutcome.EMPTY, pose=pose, located_by=how, frame=frame)
        result.exclude = walls
        # the pile's voxels; no table from this frame (a box's top would pass for one)
        self.scene.update(perceive_scene(frame, exclude=walls, find_table=False), seen_at)
        charge_perception(robot, Thought.SCENE)
        heights = height_map(frame, view)
        labels, heights, seen = self._segment(frame, heights)
        tool = robot.tool
        found = blobs(labels, heights, min_blob_m2(tool))
        points = pick_points(labels, heights, found, tool)
        charge_perception(robot, Thought.BIN)
        models = self._model_poses(frame, heights, labels, found, seen, points)
        points = _model_picks(points, models, heights, tool)
        result.heights, result.labels, result.objects = heights, labels, found
        eye = robot.base_pose()
        cut = cut_by_near_wall(heights, labels, np.array([eye.x, eye.y]), HIDDEN_NEAR_M)
        result.cut = frozenset(cut)
        by_label = {b.label: b for b in found}
        under = covered_by(found, heights.heights.shape, heights.cell_m)
        cands = [
            _candidate(
                pp,
                by_label[pp.label],
                models.get(pp.label),
                heights,
                pose,
                cut=pp.label in cut,
                covered_by=under.get(pp.label, ()),
            )
            for pp in points
        ]
        result.candidates = ordered(cands, goal.order, goal.seed, goal.avoid, goal.missed_points)
        if found:
            result.outcome = BinLookOutcome.SEEN
            if not cands:
                result.reason = f"{len(found)} objects seen, none with a top the cup can seal"
        else:
            result.reason = "nothing above the bin's floor"
        ctx.feedback({"phase": "segmented", "objects": len(found), "candidates": len(cands)})
        return result
