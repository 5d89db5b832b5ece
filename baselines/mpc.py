"""Model-predictive tracking controller: linear time-varying MPC solved by ADMM (OSQP's algorithm).

Every control step, for every vehicle at once:

1. **Measure** (observation only, ``asv_gym.decode_observation``): the hull's offset e and
   heading psi_p relative to the path's closest point (on the osculating circle, as in
   ``los_pid``), u, v, r, the delivered thrust fraction, the arc l from the reference point
   to the closest point, and the path's curvature ahead: the observation's curvature at the
   reference point and the circles through consecutive preview points, at their arc lengths.
2. **Estimate disturbances** (a Luenberger observer with a constant-disturbance model): the
   3-DOF model (``mpc_model``) predicts the present state from the previous one over one
   control step with the steering the servo actually did; the prediction errors of v, r and
   e, turned into a force, a moment and a velocity (M22 dv / dt, M66 dr / dt, de / dt), drive
   first-order estimates d_Y (N), d_N (N m), d_e (m/s) with time constants ``tau_force_s``,
   ``tau_moment_s``, ``tau_cross_s``. A constant lateral force (wave drift, wind) or a cross
   current then leaves no steady offset: the model the QP predicts with includes it. The time
   constants (10 / 10 / 20 s) are slower than the waves: on v1 physics the hull's
   wave-frequency sway and yaw, which the 3-DOF model does not contain, otherwise enter the
   estimates (with 2 / 2 / 5 s, tuned before the sea had first-order sway and yaw loads,
   training seeds 2000-2009 in sea 3 gave 0.341 / 0.387 / 0.361 m steady-state RMS on line /
   circle / random; with 10 / 10 / 20 s 0.318 / 0.350 / 0.320 m; 20 / 20 / 40 s 0.316 / 0.354 /
   0.323 m).
3. **Linearise** the model about the nominal plan (the last solution, shifted by one control
   step) over H steps of h s with RK4 and its exact Jacobians (the chain rule through the four
   stages, forward mode, ``mpc_model.step_jac``; finite differences until 25 December 2026), and
   **condense** it into a QP in the deviations of the steering angles alpha_1..alpha_H (and, in
   ``rudder_thrust`` mode, the thrust commands f_0..f_H-1) from that plan.
4. **Solve** every vehicle's QP (warm-started from the plan) with OSQP's ADMM, compiled, dense and
   per vehicle (``MPCConfig.solver="admm"``, default; ``mpc_model.solve_qps``: each vehicle stops on
   its own residual, one Cholesky factor per vehicle and step size), or as one block-diagonal OSQP
   problem for the whole batch (``solver="osqp"``, the ``mpc`` extra):
   minimise sum_k W_e e_k^2 + W_ed e_dot_k^2 + W_r (psi_p_dot)_k^2 (+ W_l l_k^2 + W_ld l_dot_k^2
   with thrust) + R_a sum (alpha_k+1 - alpha_k)^2 (+ R_f sum (f_k - f_k-1)^2), the last stage
   weighted ``terminal_weight`` times, subject to |alpha_k| <= alpha_max, |alpha_k+1 -
   alpha_k| <= rate_max h and f_min <= f_k <= 1 (hard constraints; the thrust range is
   [0, 1], f_min = 0.1 because the thruster steers: at zero thrust the steering angle has no
   effect, the linearised QP sees no way to turn, and a hull that has stopped to wait for a
   slow reference stays stuck pointing away from it; measured on ``hover`` before the floor). The cost has no term in
   alpha itself or in the heading: holding a crab angle against a side force costs nothing,
   which is what makes the tracking offset-free.
5. **Apply** the angle the plan reaches one control step ahead, alpha_0 + (alpha_1 - alpha_0)
   dt / h, clipped to what the servo can reach in dt (a no-op up to solver tolerance), and
   in ``rudder_thrust`` mode f_0; in ``rudder`` mode the cruise thrust is held.

State: one row per env (``state_size`` = 14 + 2 H): [started, d_Y, d_N, d_e, the previous
measured model state (7), the previous thrust command, steering angle and curvature, the plan
alpha_1..alpha_H, the plan f_0..f_H-1]; zero where ``episode_start`` is True (a zero row
means "first step"). The warm start is that stored plan: the QP starts from it (x = 0, zero
duals, the initial ADMM step), so an action depends on (obs, state) alone. The policy object keeps
only the OSQP problem objects (one per batch size, ``solver="osqp"``) and diagnostics (``timings``,
``iters``: the batch's largest, ``status``). With ``"admm"`` a row of a batch and the same row alone
give the same bits; with ``"osqp"`` a batch is one QP whose ADMM stops on the whole batch's residual,
so they agree to the solver tolerance (eps 1e-6). The two solvers' actions agree to that tolerance
(measured: at most 1.4e-6 at N = 1 and 8.9e-6 at N = 64 over 150 steps in sea state 4).

Defaults (``MPCConfig``) and how they were chosen: h = 0.2 s (two control steps; the
model's stiffest mode, the quadratic yaw damping at |r| = 0.5 rad/s, is ~11 rad/s and RK4
needs h lambda < 2.8), H = 30 (a 6 s horizon, ~10 m of path at cruise, reaching the second
preview point). Weights, each the inverse square of an error one would accept: 1/(0.3 m)^2
on e, 1/(0.25 m/s)^2 on e_dot, 1/(0.1 rad/s)^2 on psi_p_dot, 1/(rate_max h)^2 on the
steering increment, terminal weight 5; with thrust 1/(2 m)^2 on l, 1/(0.3 m/s)^2 on l_dot,
1/0.1^2 on the thrust increment, thrust moved every 3 steps (0.6 s).

Tuning (training seeds 2000..2009 only, 10 envs, 90 s, random starts; steady-state RMS
cross-track error after 30 s on line / circle / random, sea state 3 unless said): the first
guess (e scale 0.5 m) gave 0.026 / 0.079 / 0.040 m against lyapunov 0.040 / 0.576 / 0.245 and
los_pid 0.076 / 0.153 / 0.180, with 0.06-0.17 deg of steering change per control step against
0.25-1.07. H = 20 cost 0.001-0.009 m, H = 40 gained < 0.002 m; h = 0.3 s with H = 20 matched
H = 30; terminal weight 1 and rate weight 0.3 / 3 changed < 0.006 m. The e scale mattered
most: 0.3 m gave 0.023 / 0.062 / 0.034 (sea 5: 0.071 / 0.139 / 0.079, where 0.5 m tied
lyapunov on the line at 0.083) for 1.6x the steering activity, and was kept; 1.0 m gave
0.032 / 0.134 / 0.056. Looser e_dot and psi_p_dot scales (0.5 m/s, 0.2 rad/s) gained another
0.001-0.008 m for 2x the steering activity and were not taken: the plant's wave loads are
about to grow (first-order sway and yaw), and a calmer rudder is the more robust choice.
Timing: ``MPCController.timings`` (the eval report gives mean and p99); numbers in ``docs/baselines.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from asv_gym.threads import parallel_kernel_useful

from .common import BasePolicy
from .mpc_model import (
    NX,
    linearise_condense,
    linearise_condense_parallel,
    observer_predict,
    observer_update,
    pack_model,
    solve_qps,
    solve_qps_parallel,
)


@dataclass(frozen=True)
class MPCConfig:
    """Horizon, weights, observer and solver settings of ``MPCController`` (SI units)."""

    step_s: float = 0.2  # h, prediction step (rounded to a multiple of control_dt)
    horizon_steps: int = 30  # H
    error_scale_m: float = 0.3  # W_e = 1 / scale^2
    error_rate_scale_m_s: float = 0.25  # W_ed
    yaw_rate_scale_rad_s: float = 0.1  # W_r on psi_p_dot = r - kappa s_dot
    along_scale_m: float = 2.0  # W_l (rudder_thrust / clock timing)
    along_rate_scale_m_s: float = 0.3  # W_ld
    rate_weight: float = 1.0  # R_a = rate_weight / (rate_max h)^2
    thrust_rate_scale: float = 0.1  # R_f = 1 / scale^2 (per step of h)
    thrust_block_steps: int = 3  # the thrust plan moves every this many steps (move blocking)
    terminal_weight: float = 5.0
    min_thrust_fraction: float = 0.1  # f >= this in rudder_thrust mode: keeps steering authority (see docstring)
    tau_force_s: float = 10.0  # observer time constants: slower than the waves (module docstring)
    tau_moment_s: float = 10.0
    tau_cross_s: float = 20.0
    max_force_n: float = 60.0  # bounds of the estimates
    max_moment_nm: float = 30.0
    max_cross_m_s: float = 0.5
    disturbance_estimation: bool = True  # False: a plain (not offset-free) LTV MPC
    eps: float = 1e-6  # eps_abs = eps_rel of the stopping test
    max_iter: int = 4000
    solver: str = "admm"  # "admm": OSQP's ADMM per vehicle, compiled (mpc_model); "osqp": one OSQP problem


def _circle_curvature(p0: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
    """Signed curvature (1/m, > 0 turning to starboard in the hull frame) of the circle through 3 points."""
    u, w = p1 - p0, p2 - p1
    cross = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]
    den = np.linalg.norm(u, axis=-1) * np.linalg.norm(w, axis=-1) * np.linalg.norm(p2 - p0, axis=-1)
    ok = den > 1e-6
    return np.where(ok, 2.0 * cross / np.where(ok, den, 1.0), np.nan)


class MPCController(BasePolicy):
    """LTV-MPC on the 3-DOF model of ``KayakParams`` with disturbance estimation (module docstring).

    ``MPCController(env, config=None)``; ``timings`` holds the measured wall time per call.
    """

    RHO = 0.1  # OSQP's initial ADMM step size (its default)
    FIRST_ADAPT = 25  # the ADMM solver's first step-size update (then every 25 iterations)

    def __init__(self, env: Any, config: MPCConfig | None = None) -> None:
        super().__init__(env)
        self.cfg = cfg = config or MPCConfig()
        if cfg.solver not in ("admm", "osqp"):
            raise ValueError(f"MPCConfig.solver = {cfg.solver!r}; valid: 'admm', 'osqp'")
        if cfg.solver == "osqp":
            try:
                import osqp  # the ``mpc`` extra
            except ImportError as e:
                raise ImportError(f"MPCConfig(solver='osqp') needs OSQP: pip install osqp (the 'mpc' extra): {e}") \
                    from None
            self._osqp = osqp
        if cfg.horizon_steps < 2:
            raise ValueError(f"MPCConfig.horizon_steps = {cfg.horizon_steps} must be >= 2")
        self.n_h = max(1, int(round(cfg.step_s / self.dt)))
        self.h = self.n_h * self.dt
        self.H = int(cfg.horizon_steps)
        self.thrust_mode = self.act_dim == 2
        self.clock = self.config.reference_timing == "clock"
        self.blk = max(1, int(cfg.thrust_block_steps))
        self.nf = -(-self.H // self.blk) if self.thrust_mode else 0  # thrust decision variables
        self.nw = self.H + self.nf
        self.state_size = 14 + 2 * self.H
        p = self.config.params
        self.model = pack_model(p)
        self.rate_step = p.max_steering_rate_rad_s * self.h
        self.wg = np.array([1.0 / cfg.error_scale_m**2, 1.0 / cfg.error_rate_scale_m_s**2,
                            1.0 / cfg.yaw_rate_scale_rad_s**2, 0.0, 0.0])
        if self.thrust_mode:
            self.wg[3] = 1.0 / cfg.along_scale_m**2 if self.clock else 0.0
            self.wg[4] = 1.0 / cfg.along_rate_scale_m_s**2
        self.r_da = cfg.rate_weight / self.rate_step**2
        self.r_df = 1.0 / cfg.thrust_rate_scale**2
        self._problems: dict[int, Any] = {}
        self._parallel = parallel_kernel_useful()
        # diagnostics, never read by the controller: per predict call (wall s, vehicles), OSQP
        # iterations and status (1 solved, 2 solved inaccurate, ...)
        self.timings: list[tuple[float, int]] = []
        self.iters: list[int] = []
        self.status: list[int] = []
        self._warm_up()

    def _warm_up(self) -> None:
        """Compile (or load from numba's cache) the kernels now, so ``timings`` are solve times."""
        H, x = self.H, np.zeros((1, NX))
        x[0, 2] = 1.0
        a, f = np.zeros((1, H + 1)), np.full((1, H), 0.5)
        args = (x, a, f, np.full(1, 0.5), np.zeros((1, 2)) + [0.0, 1.0], np.zeros((1, 2)), np.ones(1), np.zeros((1, 3)),
                self.model, self.h, self.wg, 1.0, self.r_da, self.r_df, self.thrust_mode, self.blk,
                np.empty((1, self.nw, self.nw)), np.empty((1, self.nw)), np.empty((1, H + 1, NX)))
        linearise_condense(*args)
        if self._parallel:
            linearise_condense_parallel(*args)
        m = 2 * H + self.nf
        qp = (np.eye(self.nw)[None] * 10.0, np.ones((1, self.nw)), -np.ones((1, m)), np.ones((1, m)), H, self.RHO,
              self.cfg.eps, 10, 5, np.empty((1, self.nw)), np.empty(1, np.int64), np.empty(1, np.bool_))
        solve_qps(*qp)
        if self._parallel:
            solve_qps_parallel(*qp)
        observer_predict(x[0].copy(), 0.0, 0.0, 0.5, 0.0, 1.0, np.zeros(3), self.model, self.dt, np.empty(NX))
        one = np.ones(1)
        observer_update(np.ones(1, np.bool_), x, one * 0.0, one * 0.0, one * 0.5, one * 0.0, one, x, self.model,
                        self.dt, np.ones(3), np.ones(3), np.zeros((1, 3)))

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """As ``BasePolicy.predict``; a non-finite observation or state raises ValueError (the
        QP would otherwise silently return garbage)."""
        o = np.asarray(observation, dtype=np.float64)
        bad = ~np.isfinite(o)
        if bad.any():
            idx = np.argwhere(bad)[0].tolist()
            raise ValueError(f"observation has a non-finite entry {float(o[tuple(idx)])!r} at index {idx}; "
                             "mpc needs finite observations")
        if state is not None and not np.all(np.isfinite(np.asarray(state, dtype=np.float64))):
            raise ValueError("mpc policy state has non-finite entries; pass the state predict returned, or None")
        return super().predict(o, state, episode_start, deterministic)

    # --- measurements -------------------------------------------------------------------
    def measure(self, d: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(X (N, NX) model state, curvature nodes: arc (N, P+1) m, curvature (N, P+1) 1/m)."""
        kappa = d["reference_curvature"]
        a, c = d["along_track_error"], d["cross_track_error"]
        theta = np.arctan2(kappa * a, 1.0 - kappa * c)
        rho = np.sqrt((kappa * a) ** 2 + (1.0 - kappa * c) ** 2)
        e = (2.0 * c - kappa * (a * a + c * c)) / (1.0 + rho)
        small = np.abs(kappa) < 1e-9
        arc = np.where(small, a, theta / np.where(small, 1.0, kappa))
        psi = np.arctan2(np.sin(d["heading_error"] - theta), np.cos(d["heading_error"] - theta))
        X = np.stack([e, psi, d["u"], d["v"], d["r"], d["thrust_fraction"], arc], axis=1)
        # curvature ahead: circles through consecutive preview points, at their arc lengths
        n = len(kappa)
        pv = d["preview"]
        ce, se = np.cos(d["heading_error"]), np.sin(d["heading_error"])
        p0 = np.stack([ce * -a + se * -c, -se * -a + ce * -c], axis=-1)  # reference point, hull frame
        pts = np.concatenate([p0[:, None], pv], axis=1)  # (N, P+1, 2)
        P = pv.shape[1]
        nodes_s = np.zeros((n, P + 1))
        nodes_k = np.repeat(kappa[:, None], P + 1, axis=1)
        if P >= 1:
            seg = np.linalg.norm(np.diff(pts, axis=1), axis=-1)
            nodes_s[:, 1:] = np.cumsum(np.maximum(seg, 1e-3), axis=1)
        else:
            nodes_s = np.array([[0.0]]).repeat(n, 0)
        if P >= 2:
            kk = _circle_curvature(pts[:, :-2], pts[:, 1:-1], pts[:, 2:])  # at points 1..P-1
            kk = np.where(np.isfinite(kk), kk, kappa[:, None])
            nodes_k[:, 1:P] = kk
            nodes_k[:, P] = kk[:, -1]
        return X, nodes_s, nodes_k

    # --- QP --------------------------------------------------------------------------------
    def _problem(self, n: int) -> tuple[Any, np.ndarray]:
        """The OSQP problem of a batch of n vehicles (built once per n) and its P-value index."""
        if n in self._problems:
            return self._problems[n]
        H, nw = self.H, self.nw
        blk = sp.triu(np.ones((nw, nw)), format="csc")
        P = sp.block_diag([blk] * n, format="csc")
        P.sort_indices()
        cols = np.repeat(np.arange(P.shape[1]), np.diff(P.indptr))
        rows = P.indices
        # flat index into hess (n, nw, nw) of every stored value, in OSQP's order
        pidx = (cols // nw) * nw * nw + (rows % nw) * nw + (cols % nw)
        D = sp.eye(H, format="csc") - sp.eye(H, k=-1, format="csc")  # alpha_k+1 - alpha_k, alpha_0 fixed
        Ablk = sp.vstack([sp.eye(H), D]) if not self.thrust_mode else sp.bmat(
            [[sp.eye(H), None], [D, None], [None, sp.eye(self.nf)]])
        A = sp.block_diag([Ablk] * n, format="csc")
        prob = self._osqp.OSQP()
        m = A.shape[0]
        prob.setup(P, np.zeros(P.shape[0]), A, -np.ones(m), np.ones(m), verbose=False, rho=self.RHO,
                   eps_abs=self.cfg.eps, eps_rel=self.cfg.eps, max_iter=self.cfg.max_iter, warm_starting=True,
                   # no polishing: OSQP 1.x prints a line per solve when there is no active set
                   # (osqp/osqp#785); rho adapted every 25 iterations (the default interval
                   # depends on timing) and reset before each solve (it carries over otherwise)
                   polishing=False, adaptive_rho_interval=25)
        self._problems[n] = (prob, pidx)
        return prob, pidx

    def _solve_admm(self, hess: np.ndarray, grad: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Every vehicle's QP by its own ADMM (``mpc_model.solve_qps``): deviations (n, nw)."""
        n = hess.shape[0]
        z, iters, solved = np.empty((n, self.nw)), np.empty(n, np.int64), np.empty(n, np.bool_)
        solve = solve_qps_parallel if n > 1 and self._parallel else solve_qps
        solve(hess, grad, lo, hi, self.H, self.RHO, self.cfg.eps, self.cfg.max_iter, self.FIRST_ADAPT, z, iters, solved)
        self.status.append(1 if solved.all() else -2)  # OSQP's codes: solved, stopped at max_iter
        self.iters.append(int(iters.max()))
        bad = ~np.isfinite(z).all(axis=1)
        z[bad] = 0.0
        return z

    def _solve_osqp(self, n: int, hess: np.ndarray, grad: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The batch's QPs as one block-diagonal OSQP problem: deviations (n, nw)."""
        prob, pidx = self._problem(n)
        prob.update_settings(rho=self.RHO)
        prob.update(Px=hess.ravel()[pidx], q=grad.ravel(), l=lo, u=hi)
        # start from the nominal plan (x = 0) with zero duals: the solution depends on (obs, state) only
        prob.warm_start(x=np.zeros(n * self.nw), y=np.zeros(len(lo)))
        res = prob.solve(raise_error=False)
        self.status.append(res.info.status_val)
        self.iters.append(res.info.iter)
        z = res.x
        if z is None or not np.all(np.isfinite(z)):
            z = np.zeros(n * self.nw)
        return z.reshape(n, self.nw)

    def _act(self, d: dict[str, np.ndarray], state: np.ndarray | None) -> tuple[
            np.ndarray, np.ndarray | None, np.ndarray]:
        t0 = time.perf_counter()
        assert state is not None
        cfg, H, dt, n_h = self.cfg, self.H, self.dt, self.n_h
        n = d["u"].shape[0]
        state = state.copy()
        X, nodes_s, nodes_k = self.measure(d)
        alpha0 = d["steering_angle"]
        uref = np.ascontiguousarray(d["reference_speed"])
        started = state[:, 0] > 0.5
        dist = state[:, 1:4].copy()
        xprev = state[:, 4:11]
        fprev = state[:, 11]
        plan_a = state[:, 14:14 + H]
        plan_f = state[:, 14 + H:14 + 2 * H]
        cruise = float(self.config.cruise_thrust)
        if not self.thrust_mode:
            fprev = np.full(n, cruise)
        else:
            fprev = np.where(started, fprev, d["thrust_fraction"])

        # 2. disturbance observer (rows with a previous step)
        if cfg.disturbance_estimation and started.any():
            m22, m66 = self.model[1], self.model[2]
            gains = np.array([dt / cfg.tau_force_s * m22, dt / cfg.tau_moment_s * m66, dt / cfg.tau_cross_s])
            lim = np.array([cfg.max_force_n, cfg.max_moment_nm, cfg.max_cross_m_s])
            # every started row in one compiled call (the loop was Python's until issue 23)
            col = np.ascontiguousarray
            observer_update(started, col(xprev), col(state[:, 12]), col(alpha0), col(fprev), col(state[:, 13]), uref, X,
                            self.model, dt, gains, lim, dist)

        # 3. nominal plan: the previous plan shifted by one control step
        a_nom = np.empty((n, H + 1))
        a_nom[:, 0] = alpha0
        f_nom = np.empty((n, H))
        frac = 1.0 / n_h
        prev_a = np.concatenate([plan_a, plan_a[:, -1:]], axis=1)
        a_shift = prev_a[:, :H] + frac * (prev_a[:, 1:] - prev_a[:, :H])
        amax = self.hull.alpha_max
        a_nom[:, 1:] = np.where(started[:, None], np.clip(a_shift, -amax, amax), alpha0[:, None])
        if self.thrust_mode:
            prev_f = np.concatenate([plan_f, plan_f[:, -1:]], axis=1)
            f_shift = prev_f[:, :H] + frac * (prev_f[:, 1:] - prev_f[:, :H])
            # within [f_min, 1], so that each block's bounds f_min <= f_nom + d_f <= 1 are consistent
            f_nom[:] = np.clip(np.where(started[:, None], f_shift, fprev[:, None]), cfg.min_thrust_fraction, 1.0)
        else:
            f_nom[:] = cruise
        hess = np.empty((n, self.nw, self.nw))
        grad = np.empty((n, self.nw))
        xnom = np.empty((n, H + 1, NX))
        # vehicles are independent: threads split them (the same bits as the serial loop)
        condense = linearise_condense_parallel if n > 1 and self._parallel else linearise_condense
        condense(np.ascontiguousarray(X), a_nom, f_nom, np.ascontiguousarray(fprev),
                           np.ascontiguousarray(nodes_s), np.ascontiguousarray(nodes_k), uref, dist, self.model,
                           self.h, self.wg, float(cfg.terminal_weight), self.r_da, self.r_df, self.thrust_mode,
                           self.blk, hess, grad, xnom)

        # 4. bounds and solve
        rs = self.rate_step
        lo_a, hi_a = -amax - a_nom[:, 1:], amax - a_nom[:, 1:]
        da = np.diff(a_nom, axis=1)
        lo_r, hi_r = -rs - da, rs - da
        blocks_l, blocks_u = [lo_a, lo_r], [hi_a, hi_r]
        if self.thrust_mode:  # every step of a block within [f_min, 1]
            pad = np.pad(f_nom, ((0, 0), (0, self.nf * self.blk - H)), mode="edge").reshape(n, self.nf, self.blk)
            blocks_l.append(cfg.min_thrust_fraction - pad.min(axis=2))
            blocks_u.append(1.0 - pad.max(axis=2))
        lo = np.concatenate(blocks_l, axis=1).ravel()
        hi = np.concatenate(blocks_u, axis=1).ravel()
        if cfg.solver == "admm":
            z = self._solve_admm(hess, grad, lo.reshape(n, -1), hi.reshape(n, -1))
        else:
            z = self._solve_osqp(n, hess, grad, lo, hi)
        z = z.reshape(n, self.nw)
        alpha_plan = np.clip(a_nom[:, 1:] + z[:, :H], -amax, amax)
        # 5. the angle one control step along the first ramp, within the servo's reach in dt
        reach = self.config.params.max_steering_rate_rad_s * dt
        cmd = alpha0 + (alpha_plan[:, 0] - alpha0) / n_h
        cmd = np.clip(np.clip(cmd, alpha0 - reach, alpha0 + reach), -amax, amax)
        f_cmd = None
        if self.thrust_mode:
            f_plan = np.clip(f_nom + np.repeat(z[:, H:], self.blk, axis=1)[:, :H], cfg.min_thrust_fraction, 1.0)
            f_cmd = f_plan[:, 0]
            state[:, 11] = f_cmd
            state[:, 14 + H:] = f_plan
        else:
            state[:, 11] = cruise
        state[:, 0] = 1.0
        state[:, 1:4] = dist
        state[:, 4:11] = X
        state[:, 12] = alpha0
        state[:, 13] = nodes_k[:, 0]
        state[:, 14:14 + H] = alpha_plan
        self.timings.append((time.perf_counter() - t0, n))
        return cmd, f_cmd, state
