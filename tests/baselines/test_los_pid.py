"""LOS-PID tracks every trajectory type in sea state 3 with bounded cross-track error.

10 envs per trajectory (test seeds, default random initial state: along +/-2 m, cross
+/-5 m, heading +/-30 deg), 120 s. ``rudder`` mode for every trajectory except ``hover``,
whose reference point (1 m/s) is slower than the hull at cruise thrust: it runs in
``rudder_thrust`` mode with the along-track speed controller. In ``rudder`` mode the hull
falls behind the time-parameterised reference in turns and waves, and the env's
cross-track error (measured from the reference point's tangent) grows with that lag on
curved paths. Measured RMS after 30 s on the v1 physics (mean / worst env; `python -m pytest
-s` prints them): line 0.283 / 0.430, circle 0.473 / 0.644, lawnmower 0.640 / 0.878,
figure8 0.667 / 0.890, random 0.398 / 0.537, hover 0.304 / 0.441 m. The rollouts are seeded
and deterministic, so the bounds are the measured values + 10 % (rounded up to 0.01 m): room
for floating-point differences between machines, not for a weaker controller or model.
"""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import asv_gym
from asv_gym import seeds
from baselines import LOSPIDController, rollout

# (mean over envs, worst env) bounds on the RMS cross-track error after 30 s, metres
BOUNDS = {"line": (0.32, 0.48), "circle": (0.53, 0.71), "lawnmower": (0.71, 0.97), "figure8": (0.74, 0.98),
          "random": (0.44, 0.60), "hover": (0.34, 0.49)}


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
    print(f"\n{trajectory}: RMS cross-track after 30 s, mean {rms.mean():.3f} m, worst {rms.max():.3f} m")
    mean_bound, worst_bound = BOUNDS[trajectory]
    assert rms.mean() < mean_bound, rms
    assert rms.max() < worst_bound, rms
