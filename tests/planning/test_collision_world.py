"""The planning scene: the whole robot, hand and cup included, against perceived obstacles."""

from __future__ import annotations

import numpy as np
import pytest
from planning_scenes import NEUTRAL_Q, desk_world, pick_pose

from top_app.planning import robot_model
from top_app.planning.collision import HELD, CollisionWorld
from top_app.planning.kinematics import cup_pose
from top_app.robot import description
from top_app.sim import robot_body


@pytest.fixture(scope="module")
def world():
    w = desk_world(padding=0.0, spam=False)
    yield w
    w.close()


def test_the_planner_loads_the_robot_as_the_simulator_does():
    """Planning may not import the simulator, so it restates pybullet's load flags (the names
    are the robot description's, shared by both)."""
    assert robot_model.LOAD_FLAGS == robot_body.LOAD_FLAGS


def test_neutral_is_free_and_the_cup_frame_is_where_the_model_says(world):
    assert world.collisions(NEUTRAL_Q) == []
    zero = cup_pose(world, np.zeros(len(NEUTRAL_Q)))
    assert np.allclose(zero.position, [0.158, 0.049, 0.8755], atol=1e-3)
    assert zero.rotation.as_matrix()[:, 2] @ [0, 0, 1] > 0.9999  # z out of the cup: up at zero


def test_the_hand_in_the_table_box_collides_and_says_what_touches_what(world):
    inside = pick_pose((0.75, 0.0), 0.70)  # the cup 2 cm under the desk top
    assert world.in_collision(inside)
    reasons = world.collisions(inside)
    assert any("touches table" in r for r in reasons), reasons
    assert any(r.startswith(("hand_", "suction")) for r in reasons), reasons
    assert not world.in_collision(inside, ignore=("table",))
    assert not world.in_collision(pick_pose((0.75, 0.0), 0.80))  # 8 cm above it


def test_self_collision_and_joint_limits():
    with CollisionWorld() as w:
        folded = NEUTRAL_Q.copy()
        folded[4] = -2.62  # arm folded down at the lowest lift: it hits the base
        reasons = w.collisions(folded)
        assert any("base_link" in r for r in reasons), reasons
        beyond = NEUTRAL_Q.copy()
        beyond[3] = 0.8  # arm lift beyond 0.69
        assert w.collisions(beyond) == ["arm_lift_joint beyond its limits"]


def test_the_head_tilted_all_the_way_down_is_no_self_collision():
    """The model's head box meets the torso's top plate below -1.1 rad, the real head does
    not (a lay-down looked at the box by the base with -1.24 and then had no IK at all)."""
    with CollisionWorld(padding=0.01) as w:
        down = NEUTRAL_Q.copy()
        down[description.CONTROLLED.index("head_tilt_joint")] = -1.57
        for pan in (-1.0, 0.0, 1.0):
            down[description.CONTROLLED.index("head_pan_joint")] = pan
            assert w.collisions(down) == [], pan


def test_padding_turns_a_near_miss_into_a_collision():
    near = pick_pose((0.75, 0.0), 0.725)  # the cup rim 5 mm over the desk
    with desk_world(padding=0.0, spam=False) as bare:
        assert not bare.in_collision(near)
        assert 0.003 < bare.clearance(near) < 0.007
    with desk_world(padding=0.01, spam=False) as padded:
        assert padded.in_collision(near)
        padded.set_padding(0.0, link_padding={"hand_suction_link": 0.01})  # the cup alone
        assert padded.in_collision(near)
        padded.set_padding(0.01)
        with padded.padding_as(0.0):  # the last millimetres of a descent
            assert not padded.in_collision(near)
        assert padded.in_collision(near) and padded.padding == 0.01


def test_an_attached_card_collides_where_the_bare_hand_does_not():
    q = pick_pose((0.75, 0.0), 0.80)
    with CollisionWorld() as w:
        cup = cup_pose(w, q)
        # a small block level with the rim, 35 mm along the hand's long side: the card (86 mm
        # long, centred on the cup) reaches it, the cup (18 mm) and the fingers do not
        block = cup.transform_points(np.array([[0.0, 0.035, 0.0004]]))[0]
        w.add_box("block", block, (0.002, 0.002, 0.002))
        assert not w.in_collision(q)
        w.attach_box((0.027, 0.043, 0.0004), ((0.0, 0.0, 0.0004), (0.0, 0.0, 0.0, 1.0)))
        assert w.holding
        assert w.collisions(q) == [f"{HELD} touches block"]
        w.remove("block")
        assert not w.in_collision(q)  # the card against the cup itself is not a collision
        w.add_box("block", block, (0.002, 0.002, 0.002))
        w.detach()
        assert not w.in_collision(q)


def test_voxels_as_compound_bodies_agree_with_one_box_per_voxel():
    rng = np.random.default_rng(3)
    ijk = np.unique(rng.integers(0, 40, size=(150, 3)), axis=0)
    centres = np.array([0.35, -0.3, 0.35]) + (ijk + 0.5) * 0.015
    lo = np.array([-0.2, -0.2, -np.pi, 0, -2.6, -2.0, -1.9, -1.9, 0, 0])
    hi = np.array([0.2, 0.2, np.pi, 0.69, 0, 3.8, 1.2, 3.6, 0, 0])
    qs = rng.uniform(lo, hi, size=(150, len(lo)))
    with CollisionWorld(padding=0.005) as a, CollisionWorld(padding=0.005) as b:
        a.add_voxels("voxels", centres, 0.015)
        for k, c in enumerate(centres):
            b.add_box(f"v{k}", c, (0.0075, 0.0075, 0.0075))
        assert len(a._obstacles["voxels"].bodies) <= 2  # a multibody or two, not 150 bodies
        ra = np.array([a.in_collision(q) for q in qs])
        rb = np.array([b.in_collision(q) for q in qs])
    assert 20 < ra.sum() < 140  # the test means something
    assert (ra != rb).sum() <= 2  # the narrow phase rounds differently at exact contact


def test_remove_and_names():
    with desk_world(padding=0.0) as w:
        assert set(w.obstacles()) == {"floor", "table", "voxels"}
        inside = pick_pose((0.75, 0.0), 0.70)
        w.remove("table")
        assert not w.in_collision(inside, ignore=("voxels",))
        with pytest.raises(ValueError):
            w.add_box("floor", (0, 0, 0), (1, 1, 1))
        with pytest.raises(KeyError):
            w.remove("table")


def test_touching_lets_only_the_named_links_touch_and_only_for_a_while(world):
    inside = pick_pose((0.75, 0.0), 0.70)  # the cup 2 cm under the desk top
    hand_only = [r for r in world.collisions(inside) if r.split()[0] in description.HAND_LINKS]
    assert hand_only, world.collisions(inside)
    with world.touching("table", description.HAND_LINKS):
        left = world.collisions(inside)
        assert not any(r.split()[0] in description.HAND_LINKS for r in left), left
    assert any(r.split()[0] in description.HAND_LINKS for r in world.collisions(inside))
