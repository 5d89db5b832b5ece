"""LOS-PID tracks every trajectory type in sea state 3 with bounded cross-track error.

10 envs per trajectory (test seeds, default random initial state: along +/-2 m, cross
+/-5 m, heading +/-30 deg), 120 s. ``rudder`` mode for every trajectory except ``hover``,
whose reference point (1 m/s) is slower than the hull at cruise thrust: it runs in
``rudder_thrust`` mode with the along-track speed controller. In ``rudder`` mode the hull
falls behind the time-parameterised reference in turns and waves, and the env's
cross-track error (measured from the reference point's tangent) grows with that lag on
curved paths, hence the larger bounds there. Measured RMS after 30 s (mean / worst env):
line 0.09 / 0.18, circle 0.85 / 2.13, lawnmower 0.62 / 1.23, figure8 1.01 / 2.47,
random 0.38 / 1.16, hover 0.28 / 0.68 m.
"""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import asv_gym
from asv_gym import seeds
from baselines import LOSPIDController, rollout

# (mean over envs, worst env) bounds on the RMS cross-track error after 30 s, metres
BOUNDS = {"line": (0.3, 0.6), "circle": (1.5, 3.0), "lawnmower": (1.2, 2.5), "figure8": (1.8, 3.5),
          "random": (0.8, 2.0), "hover": (0.6, 1.2)}


def test_bounds_cover_every_trajectory():
    assert set(BOUNDS) == set(asv_gym.TRAJECTORY_NAMES)


@pytest.mark.parametrize("trajectory", list(BOUNDS))
def test_los_pid_tracks_in_sea_state_3(trajectory):
    mode = "rudder_thrust" if trajectory == "hover" else "rudder"
    n = 10
    env = asv_gym.ASVTrackingVectorEnv(num_envs=n, sea_state=3, trajectory=trajectory, action_mode=mode,
                                       autoreset_mode=AutoresetMode.DISABLED)
    res = rollout(env, LOSPIDController(env), seed=seeds.test_seed(0, n))
    assert not res["terminated"].any()
    assert res["time"][-1] == pytest.approx(120.0)
    late = res["cross_track_error"][res["time"] > 30.0]
    rms = np.sqrt((late**2).mean(axis=0))
    mean_bound, worst_bound = BOUNDS[trajectory]
    assert rms.mean() < mean_bound, rms
    assert rms.max() < worst_bound, rms
