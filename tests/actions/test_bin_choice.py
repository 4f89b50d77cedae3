"""The bin's choices: highest first (seed 001) against a seeded random order, and seed 001's
tool tilts in 5-degree steps leaning in from the bin's middle; a pick point next to a wall
gets a tilted grasp whose descent is collision-free where the straight one is not."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from actions.bin_candidates import Candidate, ordered
from actions.bin_look import bin_view, wall_regions
from actions.bin_pick import TILT_LIMIT_DEG, grasps
from actions.descent import descent_path
from top_app.perception.bin.blobs import Blob
from top_app.perception.bin.cover import covered_by
from top_app.perception.bin.model_pose import ModelPose
from top_app.perception.bin.pick_points import PickPoint
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.scene import PlanningScene, StorageBoxModel
from top_app.robot.types import Pose


def _cand(label: int, top: float, score: float, xy=(0.0, 0.0)) -> Candidate:
    blob = Blob(label, 0.006, np.array(xy), 0.0, 0.085, 0.073, np.zeros((4, 2)), top, 1.0,
                np.zeros((0, 2), int))  # fmt: skip
    pick = PickPoint(label, np.array(xy), top, np.array([0.0, 0.0, 1.0]), score, 1, 1, math.inf)
    point = np.array([xy[0], xy[1], top])
    up = np.array([0.0, 0.0, 1.0])
    return Candidate(point, up, point.copy(), 0.0, (0.085, 0.073, top), pick, blob)


def test_highest_first_takes_the_top_layer_first_and_the_best_point_within_it():
    low_best = _cand(1, 0.028, 0.99)
    top_a, top_b = _cand(2, 0.058, 0.6), _cand(3, 0.052, 0.9)  # one layer (within 12 mm)
    order = ordered([low_best, top_a, top_b], "highest_first")
    assert [c.blob.label for c in order] == [3, 2, 1]


def _drawn(label: int, top: float, rows: slice, cols: slice) -> Blob:
    mask = np.zeros((60, 80), bool)
    mask[rows, cols] = True
    cells = np.column_stack(np.nonzero(mask))
    return Blob(label, 0.0, cells.mean(0), 0.0, 0.1, 0.05, np.zeros((4, 2)), top, 1.0, cells)


def test_an_object_a_higher_one_touches_is_covered_and_tried_after_it():
    """Seed 001's least covered first: two boxes lying flat (26 mm) with a box standing on its
    side (64 mm) against the first; the second lies a cell's gap from the first, at its
    height, and 2 cm from the standing box. Only the first is covered, and the standing box's
    narrow top comes before it (fresh seed 103's bin_c try 0: both flat boxes carried the
    standing one's weight and peeled off, three lifts in a row)."""
    flat = _drawn(1, 0.028, slice(10, 30), slice(10, 40))
    beside = _drawn(2, 0.030, slice(31, 50), slice(10, 40))  # one cell apart, one layer
    standing = _drawn(3, 0.064, slice(10, 26), slice(42, 50))  # 2 cells (4 mm) from flat
    apart = _drawn(4, 0.062, slice(40, 58), slice(52, 60))  # 12 cells (24 mm) from beside
    under = covered_by([flat, beside, standing, apart], (60, 80), 0.002)
    assert under == {1: (3,), 2: (), 3: (), 4: ()}
    touched = replace(_cand(1, 0.028, 0.99), covered_by=under[1])
    narrow_top = replace(_cand(3, 0.064, 0.5), size=(0.1, 0.03, 0.064))
    assert [c.blob.label for c in ordered([touched, narrow_top], "highest_first")] == [3, 1]
    free = _cand(2, 0.030, 0.4)  # not covered: before the narrow top, as before
    order = ordered([touched, narrow_top, free], "highest_first")
    assert [c.blob.label for c in order] == [2, 3, 1]
    assert [c.blob.label for c in ordered([touched, free], "random", seed=1)] == [2, 1]


def test_the_random_order_is_seeded():
    cands = [_cand(k, 0.03 * k, 0.5) for k in range(1, 7)]
    first = [c.blob.label for c in ordered(cands, "random", seed=5)]
    assert first == [c.blob.label for c in ordered(cands, "random", seed=5)]
    assert sorted(first) == list(range(1, 7))
    assert any(first != [c.blob.label for c in ordered(cands, "random", seed=s)] for s in range(4))


def test_the_tilts_step_by_5_degrees_and_lean_in_from_the_middle():
    cand = _cand(1, 0.03, 0.9, xy=(0.8, 0.0))
    centre = np.array([0.6, 0.0, 0.0])  # the bin's middle lies at -x of the point
    tries = grasps(cand, centre)
    tilts = sorted({t for _, t in tries})
    assert tilts == [0.0, 5.0, 10.0] and max(tilts) == TILT_LIMIT_DEG
    for grasp, tilt in tries:
        hover = grasp.hover(0.1)
        angle = math.degrees(math.acos(-grasp.axis[2]))
        assert angle == pytest.approx(tilt, abs=1e-6)
        if tilt:
            assert hover[0] < cand.point[0]  # the hand comes in from the middle's side


@pytest.fixture(scope="module")
def bin_scene():
    """A bin 30 x 36 cm inside, walls 10 cm, on the floor 0.6 m ahead of the robot."""
    scene = PlanningScene(padding=0.01)
    model = StorageBoxModel((0.32, 0.38, 0.11), 8, 0.06, 0.01)
    pose = Pose(np.array([0.62, 0.0, 0.055 + 0.45]), np.array([0.0, 0.0, 0.0, 1.0]))
    scene.world.add_box("bench", np.array([0.62, 0.0, 0.225]), np.array([0.25, 0.7, 0.225]),
                        np.array([0.0, 0.0, 0.0, 1.0]))  # fmt: skip
    scene.set_bin("bin_a", model, pose)
    yield scene, model, pose
    scene.close()


def _free_descents(scene, grasp, hover=0.08):
    q0 = np.zeros(len(scene.world.limits.lower))
    goals = solve_cup_pose(scene.world, grasp.hover(hover), grasp.axis, grasp.yaw, q0)
    return [q for q in goals if descent_path(scene.world, q, hover).ok]


def test_a_pick_point_at_a_wall_gets_a_tilted_grasp_with_a_free_descent(bin_scene):
    scene, model, pose = bin_scene
    view = bin_view(model, pose)
    assert len(wall_regions(model, pose)) == 5
    # the top of a box (28 mm) whose pick point is 20 mm from the inside of the left wall
    inner_y = view.inner[1] / 2
    point = view.floor.position + np.array([0.0, inner_y - 0.02, 0.028])
    cand = _cand(1, float(point[2]), 0.9, xy=(float(point[0]), float(point[1])))
    tries = grasps(cand, pose.position)
    first_free = next(((g, t) for g, t in tries if _free_descents(scene, g)), None)
    assert first_free is not None
    _, tilt = first_free
    assert tilt > 0, "a straight approach beside the wall should meet it"
    # and well away from the walls the straight approach comes first
    middle = view.floor.position + np.array([0.0, 0.0, 0.028])
    cand = _cand(1, float(middle[2]), 0.9, xy=(float(middle[0]), float(middle[1])))
    first = next(((g, t) for g, t in grasps(cand, pose.position) if _free_descents(scene, g)))
    assert first[1] == 0.0


def test_a_pick_point_whose_seal_would_carry_the_model_far_off_centre_is_left_out():
    """A workpiece (84 g) held 18 mm beside its centre of mass loads the seal past the share
    of the cup's hold the lift leaves; held 5 mm beside it, well within."""

    from top_app.perception.bin.model_pose import ModelPose

    model = ModelPose("workpiece", True, "ok", np.zeros(2), 0.0, (0.08, 0.05), 0.014, 0.014)
    plain = _cand(1, 0.014, 0.9)
    # its weight hangs half its height under its top's centre, as the look puts it
    centred = replace(plain, model=model, com=plain.centre - plain.normal * 0.007)
    for off, holds in ((0.005, True), (0.018, False)):
        c = replace(centred, point=centred.centre + np.array([off, 0.0, 0.0]))
        assert c.holds() is holds, (off, c.seal_load())
    unmodelled = _cand(2, 0.014, 0.9)
    assert unmodelled.seal_load() is None and unmodelled.holds()
    # such a point is tried last, in either order, but tried: nothing else may be left
    by_boss = replace(centred, point=centred.centre + np.array([0.018, 0.0, 0.0]))
    lower = _cand(3, 0.006, 0.5)
    for order in ("highest_first", "random"):
        assert [c.blob.label for c in ordered([by_boss, lower], order)] == [3, 1]


def test_an_unregistered_part_is_picked_nearest_its_outline_centre():
    """A workpiece whose fit was rejected keeps its mask's outline centre: of its region's
    points the one nearest that centre comes first, not the boss's middle."""
    from actions.bin_look import _model_picks
    from top_app.perception.bin.model_pose import ModelPose

    up = np.array([0.0, 0.0, 1.0])
    boss_middle = PickPoint(1, np.array([0.02, 0.0]), 0.02, up, 0.95, 1, 1, math.inf)
    inner_edge = PickPoint(1, np.array([0.006, 0.0]), 0.02, up, 0.6, 0.5, 1, math.inf)
    rejected = ModelPose("workpiece", False, "does not fit", centre=np.array([0.0, 0.0]))
    heights = _level_map(lambda x, y: np.full(x.shape, 0.02))
    picks = _model_picks([boss_middle, inner_edge], {1: rejected}, heights)
    assert np.allclose(max(picks, key=lambda p: p.score).xy, inner_edge.xy)
    # a class of one box keeps the slices' scores
    box = ModelPose("box", False, "does not fit", centre=np.array([0.0, 0.0]))
    picks = _model_picks([boss_middle, inner_edge], {1: box}, heights)
    assert np.allclose(max(picks, key=lambda p: p.score).xy, boss_middle.xy)


def _level_map(top):
    """A 0.3 x 0.2 m bin's height map, level, with heights ``top(x, y)`` (bin frame)."""
    from top_app.perception.bin.height_map import CELL_M, BinView, HeightMap
    from top_app.robot.types import Pose

    inner = (0.3, 0.2, 0.15)
    rows, cols = np.indices((round(inner[1] / CELL_M), round(inner[0] / CELL_M)))
    x, y = -inner[0] / 2 + (cols + 0.5) * CELL_M, -inner[1] / 2 + (rows + 0.5) * CELL_M
    view = BinView(Pose(np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])), inner)
    return HeightMap(top(x, y), CELL_M, view)


def test_a_registered_part_is_picked_where_its_model_says_only_if_the_depth_sees_that_face():
    """The workpiece registered flat, front up: its model's pick is on the plate beside the
    boss. With the plate seen there, that point; with a packet lying across it (6 mm higher),
    the region's points again, nearest the part's centre."""
    from actions.bin_look import _model_picks
    from top_app.perception.bin.model_pose import ModelPose

    pose = np.eye(4)
    pose[2, 3] = 0.003  # the plate's centre: its back on the floor
    model = ModelPose("workpiece", True, "ok", np.zeros(2), 0.0, (0.08, 0.05), 0.014, 0.014,
                      0.97, True, pose)  # fmt: skip
    up = np.array([0.0, 0.0, 1.0])
    on_boss = PickPoint(1, np.array([0.018, 0.0]), 0.014, up, 0.95, 1, 1, math.inf)

    def plate(x, y):
        inside = (np.abs(x) < 0.04) & (np.abs(y) < 0.025)
        boss = (np.abs(x - 0.018) < 0.015) & (np.abs(y) < 0.015)
        return np.where(boss, 0.014, np.where(inside, 0.006, 0.0))

    (seen,) = (p for p in _model_picks([on_boss], {1: model}, _level_map(plate)) if p.score == 1)
    assert seen.z == pytest.approx(0.006) and abs(seen.xy[0] - 0.018) > 0.015  # beside the boss

    def covered(x, y):
        packet = (np.abs(x - seen.xy[0]) < 0.02) & (np.abs(y - seen.xy[1]) < 0.03)
        return np.where(packet, 0.012, plate(x, y))

    picks = _model_picks([on_boss], {1: model}, _level_map(covered))
    assert [p.xy.tolist() for p in picks] == [on_boss.xy.tolist()]


def test_each_object_gets_its_best_point_tried_before_any_second_one():
    a1, a2, a3 = (_cand(1, 0.05, s, xy=(0.0, 0.01 * k)) for k, s in enumerate((0.9, 0.85, 0.8)))
    b1 = _cand(2, 0.05, 0.6, xy=(0.1, 0.0))  # the same layer, a worse point
    for order in ("highest_first", "random"):
        got = ordered([a1, a2, a3, b1], order, seed=1)
        assert {got[0].blob.label, got[1].blob.label} == {1, 2}
        assert [c.pick.score for c in got if c.blob.label == 1] == [0.9, 0.85, 0.8]


def test_the_target_s_region_covers_its_whole_top_whatever_the_pick_point():
    """Voxels of the target itself left in the scene stop the cup above it: the region is
    its top's rectangle round its centre, from the floor up to its top, also for a point
    part way to an end of a tilted top lying on another object."""

    from actions.bin_pick import target_region

    cand = _cand(1, 0.06, 0.9)  # a box's top 60 mm over the floor, its centre at (0, 0)
    end = replace(
        cand,
        point=np.array([0.03, 0.0, 0.05]),  # 7 of 10 to the end, 10 mm under the top's highest
        pick=replace(cand.pick, xy=np.array([0.03, 0.0]), z=0.05),
    )
    region = target_region(end)
    floor_z = 0.0
    corners = np.array([[sx * 0.0425, sy * 0.0365, z] for sx in (-1, 1) for sy in (-1, 1)
                        for z in (floor_z + 0.002, 0.06)])  # fmt: skip
    assert region.contains(corners).all()
    assert not region.contains(np.array([[0.0, 0.0, 0.085], [0.07, 0.0, 0.03]])).any()


def test_a_look_that_left_the_floor_behind_the_near_wall_unseen_is_taken_nearer():
    """5 cm of floor behind the wall nearest the robot unseen: a stand along its heading, its
    front 3 cm from the bin (on the floor here); all seen, no step."""
    from actions.bin_look import BinLookResult
    from actions.bin_stand import CLOSE_GAP_M, nearer_stand
    from actions.knee_look import BASE_FRONT_M
    from top_app.perception.bin.height_map import CELL_M, BinView, HeightMap
    from top_app.robot.types import Pose2D

    inner, outer = (0.3, 0.36, 0.1), (0.32, 0.38)
    pose = Pose(np.array([0.6, 0.0, 0.06]), np.array([0.0, 0.0, 0.0, 1.0]))
    view = BinView(Pose(np.array([0.6, 0.0, 0.01]), pose.quaternion), inner)
    rows, cols = round(inner[1] / CELL_M), round(inner[0] / CELL_M)
    seen = np.zeros((rows, cols))
    hidden = seen.copy()
    hidden[:, : round(0.05 / CELL_M)] = np.nan  # the -x wall faces the robot at x = 0
    here = Pose2D(0.0, 0.0, 0.0)
    look = BinLookResult("empty", pose=pose, heights=HeightMap(hidden, CELL_M, view))
    depth, stand = nearer_stand(look, here, [], outer)
    assert depth == pytest.approx(0.05, abs=CELL_M)
    assert stand is not None and stand.y == 0.0 and stand.yaw == 0.0
    assert stand.x == pytest.approx(0.6 - outer[0] / 2 - BASE_FRONT_M - CLOSE_GAP_M)
    look = BinLookResult("empty", pose=pose, heights=HeightMap(seen, CELL_M, view))
    assert nearer_stand(look, here, [], outer) == (0.0, None)
    # from the other side the hidden strip is behind the far wall, which hides nothing
    look = BinLookResult("empty", pose=pose, heights=HeightMap(hidden, CELL_M, view))
    assert nearer_stand(look, Pose2D(1.2, 0.0, math.pi), [], outer)[1] is None


def _slide_case(label: str | None, com_off: float | None, at=(0.0, 0.0), cut=False):
    """A pick point at ``at`` in a bin whose middle is at (0.1, 0); its object of class
    ``label``, registered with its centre of mass ``com_off`` beside the point (None: not
    known); the look's shadow cut its top where ``cut``."""
    from actions.bin_look import BinLookResult
    from top_app.perception.bin.model_pose import ModelPose

    c = _cand(1, 0.03, 0.9, xy=at)
    if label is not None:
        fit = ModelPose(label, com_off is not None, "", np.zeros(2))
        com = None if com_off is None else c.point + np.array([com_off, 0.0, -0.013])
        c = replace(c, model=fit, com=com)
    middle = Pose(np.array([0.1, 0.0, 0.06]), np.array([0.0, 0.0, 0.0, 1.0]))
    look = BinLookResult("seen", pose=middle, cut=frozenset({1} if cut else ()))
    return c, look


def test_an_object_sealed_where_its_weight_would_peel_it_off_is_slid_to_the_bins_middle():
    from actions.bin_slide import MIN_SLIDE_M, SLIDE_M, slide_for

    c, look = _slide_case("cracker_saltine", -0.03)  # 3 cm off a 100 g box's centre
    assert not c.holds()
    slide = slide_for(c, look)
    # the object's centre (at x = -0.03) towards the middle (x = 0.1), at most SLIDE_M
    assert slide == pytest.approx([SLIDE_M, 0.0])
    assert slide_for(*_slide_case("cracker_saltine", -0.005)) is None  # it holds: lifted
    assert slide_for(*_slide_case("sauce_ketchup", -0.03)) is None  # light: held off-centre
    # its centre not known: off the top's centre (the blob's centroid at the origin) it slides
    off_top, look = _slide_case(None, None, at=(0.02, 0.0))
    off_top = replace(off_top, centre=np.array([0.0, 0.0, 0.03]))
    assert slide_for(off_top, look) == pytest.approx([SLIDE_M, 0.0])
    assert slide_for(*_slide_case(None, None)) is None
    # a top the near wall's shadow cut: its centre is not known even where the point is
    assert slide_for(*_slide_case(None, None, cut=True)) == pytest.approx([SLIDE_M, 0.0])
    # an object at the middle already is off-centre for another reason
    near, look = _slide_case(None, None, at=(0.1 - MIN_SLIDE_M / 2, 0.0), cut=True)
    assert slide_for(replace(near, centre=near.point.copy()), look) is None


def test_the_descent_is_checked_as_it_is_made_down_to_the_surface(bin_scene):
    """The descent check follows the two lines the descent makes (fast, then slow from where
    the fast one ends) and gives the configuration where the cup meets the expected surface;
    where the hand would meet something on the way there, none."""
    from actions.descent import descent_reaches
    from top_app.robot.description import CUP_LINK

    scene, model, pose = bin_scene
    view = bin_view(model, pose)
    middle = view.floor.position + np.array([0.0, 0.0, 0.028])
    cand = _cand(1, float(middle[2]), 0.9, xy=(float(middle[0]), float(middle[1])))
    grasp = next(g for g, _ in grasps(cand, pose.position) if _free_descents(scene, g))
    q = _free_descents(scene, grasp)[0]
    at = descent_reaches(scene.world, q, 0.08)
    assert at is not None
    scene.world.set_configuration(at)
    cup = np.asarray(scene.world.link_pose(CUP_LINK)[0])
    assert np.linalg.norm(cup - middle) < 0.006  # a step of the line at most
    # a surface expected 15 cm under the hover lies under the bin's floor: the way down
    # meets the floor first
    assert descent_reaches(scene.world, q, 0.15) is None


def test_an_object_standing_on_a_narrow_top_is_tipped_over_across_it_towards_the_middle():
    """A box on its end (its 60 x 28 mm top 10 cm above the floor) whose pick missed is tipped
    across the top's narrow side: towards the bin's middle first, about its foot's edge on
    that side, then the other way; before a miss it is picked as it stands, and a box lying
    flat, a low narrow top and a light packet are not tipped."""
    from actions.bin_slide import TIP_RAD, tip_for

    c, look = _slide_case(None, None)
    top = np.array([0.0, 0.0, 0.10])
    standing = replace(c, centre=top, size=(0.06, 0.028, 0.10), yaw=math.pi / 2)  # long side: y
    missed = [tuple(standing.centre)]  # its pick missed before: a lift peeled it off
    assert tip_for(standing, look) == ()  # first it is picked as it stands
    first, second = tip_for(standing, look, missed)
    # the top's narrow side is along x; the middle lies at +x
    assert first.pivot == pytest.approx((0.014, 0.0, 0.0), abs=1e-9)
    assert second.pivot == pytest.approx((-0.014, 0.0, 0.0), abs=1e-9)
    assert first.angle == TIP_RAD
    # turning about the axis by a positive angle takes the top towards the middle
    arm = np.asarray(standing.centre) - np.asarray(first.pivot)
    turned = Rotation.from_rotvec(np.asarray(first.axis) * first.angle).apply(arm)
    assert turned[0] > arm[0] + 0.05 and abs(turned[1] - arm[1]) < 1e-9
    assert tip_for(c, look, [tuple(c.centre)]) == ()  # a 85 x 73 mm top: lying flat
    low = replace(standing, size=(0.06, 0.028, 0.035))  # on its side, not standing
    assert tip_for(low, look, missed) == ()
    light = replace(standing, model=ModelPose("sauce_ketchup", True, "", np.zeros(2)))
    assert tip_for(light, look, missed) == ()


def test_an_object_s_points_near_a_missed_pick_come_after_its_other_points():
    """The object's best point missed (it touched and sealed nothing): the next look tries
    its other points first, whatever the order, and the missed one last of them."""
    a1, a2, a3 = (_cand(1, 0.05, s, xy=(0.0, 0.02 * k)) for k, s in enumerate((0.9, 0.85, 0.8)))
    missed = [tuple(a1.point + np.array([0.005, 0.0, 0.0]))]  # within the cup's lip of a1
    for order in ("highest_first", "random"):
        assert ordered([a1, a2, a3], order, seed=1)[0] is a1
        got = ordered([a1, a2, a3], order, seed=1, missed_points=missed)
        assert [c.pick.score for c in got] == [0.85, 0.8, 0.9]


def test_the_hand_is_turned_all_round_since_the_cup_sits_off_the_palm_s_middle():
    cand = _cand(1, 0.03, 0.9, xy=(0.8, 0.0))
    straight = [g for g, tilt in grasps(cand, np.array([0.6, 0.0, 0.0])) if tilt == 0.0]
    turns = sorted(round(math.degrees(g.yaw - cand.yaw)) % 360 for g in straight)
    assert turns == [0, 45, 90, 135, 180, 225, 270, 315]
    assert [g.label for g in straight[:4]] == [f"turned {t}" for t in (0, 90, 45, 135)]
