"""Registration of an object's observed points to its model: each initial pose refined by
small-gicp's ICP against the part of the model the camera sees, the best fit kept.

Why this direction (observed points as ICP's source, the model as its target): in a bin the
observed cloud is a subset of the visible model (neighbours, the bin's wall and the cut hide
parts), so each observed point looking for its nearest model point is right even then; the
reverse would drag hidden model parts onto whatever was seen.

Two passes per hypothesis: a coarse point-to-plane one (wide correspondences, to pull in a yaw
~10 degrees and a centre ~1 cm off; it converges in few iterations) against the model visible
from the hypothesis, then a fine point-to-point one against the model visible from the coarse
result (a face may have turned towards or away from the camera). Point-to-plane alone lets the
box slide along a face the camera sees head-on (only the face's ends fix that direction, and
point-to-plane ignores ends): up to 3.2 mm off on rendered boxes, 1.7 mm with the fine
point-to-point pass (docs/registration-choice.md). small-gicp's default convergence test
(1 mm, 0.1 degree per step) stopped such slow slides early, hence the tighter epsilons.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import small_gicp
from scipy.spatial import cKDTree

from top_app.perception.registration.model_cloud import ModelCloud, visible

#: voxel size the observed and model clouds are thinned to (m): even density, so the top
#: face does not outvote the sides, and a few hundred points per object
VOXEL_M = 0.0025
COARSE_M = 0.02  # correspondence distances of the two passes
FINE_M = 0.005
#: an observed point this close to the posed model counts as fitting it (the fitness)
INLIER_M = 0.003
COARSE_TYPE, FINE_TYPE = "PLANE_ICP", "ICP"
MAX_ITERATIONS = 40


@dataclass(frozen=True)
class Trial:
    """One hypothesis after ICP."""

    pose: np.ndarray  # 4x4 model -> frame
    fitness: float
    rmse_m: float
    coverage: float


@dataclass(frozen=True)
class Registration:
    """The best fit of a model to observed points.

    ``fitness``: share of observed points within ``INLIER_M`` of the posed visible model;
    ``rmse_m``: RMS distance of those inliers; ``coverage``: share of the visible model's
    points within ``INLIER_M`` of an observed point (low where the model is larger than what
    was seen: another class, or an occluded object); ``hypothesis``: index of the winning
    initial pose; ``trials``: every hypothesis's result, in the given order.
    """

    model: ModelCloud
    pose: np.ndarray
    fitness: float
    rmse_m: float
    coverage: float
    hypothesis: int
    trials: tuple[Trial, ...]


def _transform(t: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ t[:3, :3].T + t[:3, 3]


def _scores(obs: np.ndarray, posed_model: np.ndarray) -> tuple[float, float, float]:
    """(fitness, inlier RMSE, coverage) of observed points against posed model points."""
    d_obs, _ = cKDTree(posed_model).query(obs, distance_upper_bound=INLIER_M)
    inl = np.isfinite(d_obs)
    fitness = float(inl.mean())
    rmse = float(np.sqrt(np.mean(d_obs[inl] ** 2))) if inl.any() else float("inf")
    d_mod, _ = cKDTree(obs).query(posed_model, distance_upper_bound=INLIER_M)
    return fitness, rmse, float(np.isfinite(d_mod).mean())


def _icp(
    obs: small_gicp.PointCloud,
    model_pts: np.ndarray,
    init: np.ndarray,
    max_dist: float,
    kind: str,
) -> np.ndarray:
    """One small-gicp run: observed (source, frame) onto the model (target, model frame);
    returns the refined model -> frame pose."""
    target, tree = small_gicp.preprocess_points(model_pts, downsampling_resolution=VOXEL_M)
    result = small_gicp.align(
        target,
        obs,
        tree,
        init_T_target_source=np.linalg.inv(init),
        registration_type=kind,
        max_correspondence_distance=max_dist,
        num_threads=1,
        max_iterations=MAX_ITERATIONS,
        rotation_epsilon=1e-4,
        translation_epsilon=1e-5,
    )
    return np.linalg.inv(result.T_target_source)


def _visible_at(model: ModelCloud, pose: np.ndarray, towards_camera: np.ndarray | None):
    if towards_camera is None:
        return model
    return visible(model, pose[:3, :3].T @ towards_camera)


def register(
    observed: np.ndarray,
    model: ModelCloud,
    hypotheses: Sequence[np.ndarray],
    towards_camera: np.ndarray | None = None,
) -> Registration:
    """Fit ``model`` to ``observed`` ((N, 3) points in some frame) from each initial
    model-to-frame pose in ``hypotheses``; the highest fitness wins (RMSE breaks ties).

    ``towards_camera``: the direction from the object to the camera in the same frame; the
    model is cut to the faces turned that way. None registers against the whole model.
    """
    if not hypotheses:
        raise ValueError("register needs at least one initial pose")
    pts = np.asarray(observed, float).reshape(-1, 3)
    if len(pts) < 10:
        raise ValueError(f"too few observed points to register: {len(pts)}")
    obs_cloud, _ = small_gicp.preprocess_points(pts, downsampling_resolution=VOXEL_M)
    obs = np.asarray(obs_cloud.points())[:, :3]
    trials = []
    for init in hypotheses:
        init = np.asarray(init, float)
        coarse = _icp(
            obs_cloud, _visible_at(model, init, towards_camera).points, init, COARSE_M, COARSE_TYPE
        )
        seen = _visible_at(model, coarse, towards_camera)
        fine = _icp(obs_cloud, seen.points, coarse, FINE_M, FINE_TYPE)
        seen = _visible_at(model, fine, towards_camera)
        fitness, rmse, coverage = _scores(obs, _transform(fine, seen.points))
        trials.append(Trial(fine, fitness, rmse, coverage))
    best = max(range(len(trials)), key=lambda i: (trials[i].fitness, -trials[i].rmse_m))
    b = trials[best]
    return Registration(model, b.pose, b.fitness, b.rmse_m, b.coverage, best, tuple(trials))
