"""Injected faults: motor-controller failures during trajectories, dropped camera frames.

The thesis saw three controller failures in 45 tries; a mission sets the rate. Draws come from
the mission seed, so the same seed fails the same trajectory at the same moment.
"""

from __future__ import annotations

import numpy as np

from top_app.missions.schema import FaultSpec


class FaultInjector:
    def __init__(self, spec: FaultSpec, seed: int) -> None:
        self.spec = spec
        self._trajectories = np.random.default_rng([seed, 101])
        self._frames = np.random.default_rng([seed, 202])
        self.controller_failures = 0
        self.dropped_frames = 0

    def failure_time(self, duration: float) -> float | None:
        """When (seconds into the trajectory) the controller fails, or None."""
        fail = self._trajectories.random() < self.spec.controller_failure_rate
        when = float(self._trajectories.uniform(0.1, 0.9)) * duration
        return when if fail else None

    def drop_frame(self) -> bool:
        dropped = bool(self._frames.random() < self.spec.sensor_dropout_rate)
        self.dropped_frames += dropped
        return dropped
