"""The MPC's compiled disturbance-observer step (``mpc_model.observer_update``) against the per-row
Python loop it replaced: the same estimates bit for bit, rows that have not started untouched, and the
clip at the bounds."""

from __future__ import annotations

import numpy as np

from asv_gym.physics.params import KayakParams
from baselines.mpc_model import NX, observer_predict, observer_update, pack_model


def _reference(started, xprev, a_prev, alpha0, fprev, k_prev, uref, X, c, dt, gains, lim, dist):
    dist = dist.copy()
    xhat = np.empty(NX)
    for i in np.flatnonzero(started):
        observer_predict(np.ascontiguousarray(xprev[i]), a_prev[i], alpha0[i], fprev[i], k_prev[i], uref[i], dist[i],
                         c, dt, xhat)
        innov = np.array([X[i, 3] - xhat[3], X[i, 4] - xhat[4], X[i, 0] - xhat[0]]) / dt
        dist[i] = np.clip(dist[i] + gains * innov, -lim, lim)
    return dist


def test_observer_update_is_the_per_row_loop_bit_for_bit():
    rng = np.random.default_rng(3)
    n = 12
    c = pack_model(KayakParams())
    xprev = rng.normal(0.0, 0.3, (n, NX))
    xprev[:, 2] += 1.5
    X = xprev + rng.normal(0.0, 0.05, (n, NX))
    started = rng.uniform(size=n) > 0.3
    started[0], started[1] = True, False
    dist = rng.normal(0.0, [20.0, 10.0, 0.2], (n, 3))
    args = (started, xprev, rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n), rng.uniform(0.2, 1.0, n),
            rng.normal(0.0, 0.05, n), rng.uniform(1.0, 2.0, n), X, c, 0.1)
    for gains, lim in ((np.array([3.0, 2.0, 0.005]), np.array([60.0, 30.0, 0.5])),
                       (np.array([300.0, 200.0, 0.5]), np.array([1.0, 0.5, 0.01]))):  # the second one clips
        ref = _reference(*args, gains, lim, dist)
        got = dist.copy()
        observer_update(*args, gains, lim, got)
        assert got.tobytes() == ref.tobytes()
        assert (got[~started] == dist[~started]).all() and (got[started] != dist[started]).all()
    assert (np.abs(got[started]) == lim).any()  # the clip did bind
