"""Report writing: ``results.json``, figures (PNG), ``report.md`` and a self-contained ``report.html``.

The report is a list of blocks rendered twice (Markdown with linked images, HTML with the
images inlined as base64). ``results.json`` holds no timestamps: the same evaluation gives
the same bytes; the wall time goes into the report only.
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .evaluate import LEADERBOARD_METRICS, REFERENCE_POLICY, Evaluation, aggregate_iqm  # noqa: E402
from .figures import fig_histogram  # noqa: E402  (re-exported: the Fig. 6 analogue lives in eval/figures.py)
from .report_bound import bound_blocks  # noqa: E402

# ("h1"|"h2"|"h3"|"p", text) | ("table", header, rows) | ("img", file, caption) | ("pre", text)
# | ("video", gif, mp4 or None, caption)
Block = tuple


# ---------------------------------------------------------------------- formatting
def _num(v: float | None, digits: int) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def fmt_ci(rec: dict[str, Any], key: str, ci_key: str, digits: int = 2) -> str:
    v, ci = rec.get(key), rec.get(ci_key)
    if v is None:
        return "n/a"
    if not ci or ci[0] is None:
        return _num(v, digits)
    return f"{_num(v, digits)} [{_num(ci[0], digits)}, {_num(ci[1], digits)}]"


def sea_label(sea: Any) -> str:
    return f"WMO {sea}" if isinstance(sea, int) else str(sea)


def _slug(x: Any) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(x))


# ---------------------------------------------------------------------- figures
def _colours(names: Sequence[str]) -> dict[str, Any]:
    cmap = plt.get_cmap("tab10")
    return {n: cmap(i % 10) for i, n in enumerate(names)}


def _save(fig: Any, path: Path | None) -> Any:
    """Save ``fig`` to ``path`` and close it; ``path`` None returns the open figure (for tests)."""
    fig.tight_layout()
    if path is None:
        return fig
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return None


def _is_code(sea: Any) -> bool:
    return isinstance(sea, (int, np.integer)) and not isinstance(sea, bool)


def sea_positions(seas: Sequence[Any]) -> tuple[np.ndarray, list[int], list[int]]:
    """x positions of the sea states in ``fig_rms_vs_sea``: a WMO code at its own value (an
    ordinal scale, joined by lines), then the named presets one slot apart after a gap
    (categories, never joined to the codes). Returns (x, indices of codes, indices of presets)."""
    codes = [i for i, s in enumerate(seas) if _is_code(s)]
    presets = [i for i, s in enumerate(seas) if not _is_code(s)]
    x = np.zeros(len(seas))
    x[codes] = [float(seas[i]) for i in codes]
    start = max(x[codes]) + 1.5 if codes else 0.0
    x[presets] = start + np.arange(len(presets))
    return x, codes, presets


def fig_rms_vs_sea(ev: Evaluation, path: Path | None) -> Any:
    """RMS tracking and cross-track error vs sea state, mean with 95 % CI, one line per policy
    over the WMO codes; the named seas (``paper``, ...) as separate points right of a divider."""
    cfg = ev.config
    names = [p["name"] for p in cfg["policies"]]
    seas, trajs = cfg["sea_states"], cfg["trajectories"]
    col = _colours(names)
    fig, axes = plt.subplots(len(trajs), 2, figsize=(12, 4.2 * len(trajs)), squeeze=False)
    xs, codes, presets = sea_positions(seas)
    width = 0.24
    for row, traj in enumerate(trajs):
        for c, (key, ci_key, title) in enumerate((("rms_error_m", "rms_error_ci95", "RMS tracking error"),
                                                  ("rms_cross_track_m", "rms_cross_track_ci95",
                                                   "RMS cross-track error"))):
            ax = axes[row, c]
            for i, name in enumerate(names):
                recs = {r["sea_state"]: r for r in ev.records if r["policy"] == name and r["trajectory"] == traj}
                y = np.array([recs[s][key] if recs[s][key] is not None else np.nan for s in seas], dtype=float)
                ci = np.array([[np.nan, np.nan] if recs[s][ci_key][0] is None else recs[s][ci_key] for s in seas],
                              dtype=float)
                err = np.nan_to_num(np.abs(np.stack([y - ci[:, 0], ci[:, 1] - y])))
                off = (i - (len(names) - 1) / 2) * width / max(1, len(names) - 1)
                for idx, ls, marker, label in ((codes, "-", "o", name), (presets, "none", "s", None)):
                    if not idx:
                        continue
                    ax.errorbar(xs[idx] + off, y[idx], yerr=err[:, idx], ls=ls, marker=marker, ms=4, capsize=3,
                                color=col[name], label=name if label is not None or not codes else None)
            if codes and presets:
                ax.axvline(max(xs[codes]) + 0.75, color="0.6", ls="--", lw=0.8)
            ax.set_xticks(xs, [sea_label(s) for s in seas], rotation=20)
            ax.set_xlabel("sea state (WMO codes: lines; named seas: separate points)" if codes and presets
                          else "sea state")
            ax.set_ylabel(f"{title} (m)")
            ax.set_title(f"{title}, trajectory {traj!r}")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    return _save(fig, path)


def fig_episode(ev: Evaluation, path: Path | None) -> Any:
    """Fig. 5 analogue: one episode (the same seed) per policy: path vs reference, heading vs
    time and steering angle vs time, each row on one scale for all policies (``sharex/sharey``)."""
    names = [p["name"] for p in ev.config["policies"]]
    k = ev.showcase_episode
    fig, axes = plt.subplots(3, len(names), figsize=(4.6 * len(names), 10), squeeze=False, sharex="row",
                             sharey="row")
    from asv_gym.physics.params import KayakParams

    amax_deg = math.degrees(KayakParams().max_steering_angle_rad)  # eval runs the default hull
    for j, n in enumerate(names):
        ro = ev.showcase[n]
        m = ~np.isnan(ro["x"][:, k])
        t = ro.time[m]
        ax = axes[0, j]
        ax.plot(ro["ref_x"][m, k], ro["ref_y"][m, k], "r-", lw=1.5, label="reference")
        ax.plot(ro["x"][m, k], ro["y"][m, k], "b-", lw=1.2, label="ASV")
        ax.plot(ro["x"][0, k], ro["y"][0, k], "bo", ms=4)
        ax.set_xlabel("x, north (m)")
        ax.set_title(f"{n}: path")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax = axes[1, j]
        psi_raw = ro["heading"][m, k]
        psi = np.unwrap(psi_raw)
        psi_ref = np.unwrap(psi_raw - ro["heading_error"][m, k])  # own unwrap: the error is wrapped
        ax.plot(t, np.degrees(psi_ref), "r--", lw=1.2, label="reference heading")
        ax.plot(t, np.degrees(psi), "b-", lw=1.0, label="heading")
        ax.set_xlabel("time (s)")
        rms = float(np.sqrt(np.nanmean(ro["tracking_error"][:, k] ** 2)))
        ax.set_title(f"{n}: heading (RMS e {rms:.2f} m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax = axes[2, j]
        alpha = ro["rudder_angle"][m, k]
        tv = float(np.sum(np.abs(np.diff(alpha))))
        ax.plot(t, np.degrees(alpha), "b-", lw=0.8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("time (s)")
        ax.set_title(f"{n}: steering angle (TV {tv:.1f} rad)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("y, east (m)")
    axes[1, 0].set_ylabel("heading (deg)")
    axes[2, 0].set_ylabel("steering angle alpha (deg)")
    axes[2, 0].set_ylim(-1.08 * amax_deg, 1.08 * amax_deg)
    for ax in axes[2]:
        ax.axhline(amax_deg, color="0.5", ls=":", lw=0.8)
        ax.axhline(-amax_deg, color="0.5", ls=":", lw=0.8)
    sea, traj = ev.showcase_key
    fig.suptitle(f"Representative episode: seed {ev.showcase[names[0]].seeds[k]}, sea state {sea_label(sea)}, "
                 f"trajectory {traj!r}")
    return _save(fig, path)


# ---------------------------------------------------------------------- content
TRACK_COLS = (("RMS e (m)", "rms_error_m", "rms_error_ci95", 2), ("IQM of RMS e (m)", "iqm_rms_error_m",
              "iqm_rms_error_ci95", 2), ("RMS cross-track (m)", "rms_cross_track_m", "rms_cross_track_ci95", 2),
              ("RMS along-track (m)", "rms_along_track_m", "rms_along_track_ci95", 2),
              ("mean abs e (m)", "mean_abs_error_m", "mean_abs_error_ci95", 2),
              ("median e (m)", "median_error_m", "median_error_ci95", 2),
              ("p95 e (m)", "p95_error_m", "p95_error_ci95", 2), ("max e (m)", "max_error_m", "max_error_ci95", 2),
              ("time within 0.5 m", "within_0_5m", "within_0_5m_ci95", 3),
              ("time cross-track within 0.5 m", "within_0_5m_cross_track", "within_0_5m_cross_track_ci95", 3))
CONTROL_COLS = (("convergence time (s)", "convergence_time_s", "convergence_time_ci95", 1),
                ("cross-track convergence time (s)", "convergence_time_cross_track_s",
                 "convergence_time_cross_track_ci95", 1),
                ("steering effort mean abs alpha (rad)", "steering_effort_rad", "steering_effort_ci95", 3),
                ("steering rate TV(alpha) (rad)", "steering_rate_rad", "steering_rate_ci95", 2),
                (f"P(beats {REFERENCE_POLICY})", "p_beats_lyapunov", "p_beats_lyapunov_ci95", 2),
                (f"P(beats {REFERENCE_POLICY}) on cross-track", "p_beats_lyapunov_cross_track",
                 "p_beats_lyapunov_cross_track_ci95", 2))

METHOD_TEXT = [
    "Each policy runs the same episodes (held-out test seeds `asv_gym.seeds.test_seeds(n, offset)`, or validation "
    "seeds with --validation); in each vector env sub-env i is reset with seeds[i], so every policy meets the same "
    "sea realisation and initial offset in episode i (paired comparison). Baselines run in the task's action mode "
    "(`rudder` unless the task says otherwise), exported agents in the action mode of their policy.json, and only "
    "on tasks of that mode. The task (sea, trajectory, dynamics, episode length) is the same for all.",
    "Per episode, over the samples at t = 0, dt, ..., episode end (the reset state included): e = tracking error "
    "(distance to the reference point at time t, `info['tracking_error']`); RMS, mean, median, 95th percentile and "
    "maximum of |e|; the fraction of time with |e| <= 0.5 m; the convergence time from the initial offset (the "
    "earliest time after which |e| < 1 m until the episode ends; an episode that never settles counts as the full "
    "episode length, i.e. censored, and the 'converged' column gives the fraction that did); steering effort = mean "
    "|alpha| (rad) and steering rate = total variation sum |alpha_k+1 - alpha_k| per episode (rad).",
    "Each table cell is the mean over episodes of the per-episode value with its 95 % percentile-bootstrap "
    "confidence interval over episodes (`scipy.stats.bootstrap`, 9999 resamples, fixed generator). "
    "IQM = interquartile mean of the per-episode RMS (`scipy.stats.trim_mean(x, 0.25)`), with a bootstrap CI. "
    f"P(beats {REFERENCE_POLICY}) = fraction of paired episodes (same seed) where the policy's RMS error is lower "
    "than the Lyapunov baseline's (ties count half), with a bootstrap CI over episodes.",
    "Tracking error vs cross-track error: in the fixed-thrust 'rudder' action mode (the paper's setting) the policy "
    "only steers and cannot control its progress along the path, so the env's default reference timing there is "
    "'hull': the reference point is the hull's projection on the path and the tracking error is the distance to "
    "the path (along-track error ~0). With 'clock' timing (default in 'rudder_thrust' mode) the reference point "
    "moves at the reference speed and the along-track error counts. The cross-track error and the along-track RMS "
    "are reported alongside (RMS, time within 0.5 m and convergence time of |cross-track| < 1 m).",
    "An episode that terminates (tracking error > 50 m, capsize) contributes its samples up to the termination; the "
    "'terminated' column counts such episodes, and they count as never converged.",
    "Steady state: the samples after a fixed 30 s (the same window for every policy, so episodes stay paired; the "
    "rule and why are in asv_gym.tasks). Whole-episode RMS is dominated by the convergence from the random start "
    "(offsets up to 5 m, 30 deg); steady-state RMS measures the tracking itself.",
    "True vs control error: with sensors on, the true error (truth against the reference: what the mission gets) "
    "and the control error (the navigation estimate against the reference: what a controller can act on); their "
    "difference is navigation error, which no controller can remove. Without sensors they are equal.",
    "Low- vs wave-frequency: the cross-track error split by a zero-phase 4th-order Butterworth low-pass at 0.05 Hz "
    "(20 s). The wave-frequency part is the hull's motion in the waves, which a steering-only actuator with a 60 "
    "deg/s rate limit can barely counter; the low-frequency part (drift from current, wind and mean wave drift, "
    "slow oscillations) is what feedback can cancel.",
]


LABELS = dict(LEADERBOARD_METRICS)


def leaderboard_blocks(ev: Evaluation) -> list[Block]:
    """The leaderboard: policy x metric over the whole evaluation (every sea state and trajectory),
    best value in bold, then the paired probability of beating each classical baseline."""
    lb = ev.leaderboard
    task = ev.config.get("task")
    headline = lb["headline_metric"]
    b: list[Block] = [("h2", "Leaderboard" + (f": task `{task['name']}`" if task else ""))]
    if task:
        b.append(("p", f"Task `{task['name']}`: {task['description']}. Sea states "
                       f"{', '.join(sea_label(x) for x in task['sea_states'])}; trajectories "
                       f"{', '.join(task['trajectories'])}; env kwargs `{task['env_kwargs']}`"
                       + (f"; reset options `{task['reset_options']}`" if task["reset_options"] else "") + "."))
        if (ev.config["episodes"], ev.config["episode_s"]) != (task["episodes"], task["episode_s"]):
            b.append(("p", f"Note: this run used {ev.config['episodes']} episodes of {ev.config['episode_s']:g} s, "
                           f"not the task's protocol ({task['episodes']} of {task['episode_s']:g} s): not a "
                           "citable task result."))
    b.append(("p", f"Mean over all {next(iter(lb['rows'].values()))['episodes']} episodes per policy [95 % CI, "
                   "stratified bootstrap over the (sea state, trajectory) combinations]; best in bold. Headline: "
                   f"{LABELS.get(headline, headline)} (steady state: t >= {ev.config['steady_state_after_s']:g} s). "
                   "'control' errors use the navigation estimate, the others the truth. Steady-state means are over "
                   "the episodes that reached the window ('terminated' counts the others); in P(beats) an episode "
                   "without a value loses its pair."))
    names = list(lb["rows"])
    metrics = lb["metrics"]
    same = all(lb["rows"][n]["steady_rms_control_error_m"]["mean"] == lb["rows"][n]["steady_rms_error_m"]["mean"]
               for n in names)
    if same and headline != "steady_rms_control_error_m":  # no sensors: the control error is the true one
        metrics = [m for m in metrics if m != "steady_rms_control_error_m"]
    rows = []
    for n in names:
        row = [n]
        for m in metrics:
            cell = lb["rows"][n][m]
            digits = 1 if m in ("convergence_time_s", "episode_return", "steering_rate_rad") else 3 \
                if m != "propulsive_energy_kj" else 2
            text = fmt_ci(cell, "mean", "ci95", digits)
            row.append(f"**{text}**" if lb["best"].get(m) == n and len(names) > 1 else text)
        row.append(f"{lb['rows'][n]['terminated']} / {lb['rows'][n]['episodes']}")
        rows.append(row)
    b.append(("table", ["policy"] + [LABELS.get(m, m) for m in metrics] + ["terminated"], rows))
    b += bound_blocks(lb, headline) if lb.get("bound") else []  # only runs with the oracle and lyapunov
    bases = [x for x in ("lyapunov", "los_pid", "mpc") if x in names]
    if bases and len(names) > 1:
        b.append(("h3", f"P(beats baseline) on a paired episode, {LABELS.get(headline, headline)} [95 % CI]"))
        b.append(("table", ["policy"] + bases,
                  [[n] + [fmt_ci(lb["rows"][n]["p_beats"][x], "p", "ci95", 2) if x in lb["rows"][n]["p_beats"]
                          else "-" for x in bases] for n in names]))
    return b


def build_blocks(ev: Evaluation, figures: dict[str, str], command: str, log_hist: bool = False) -> list[Block]:
    cfg = ev.config
    names = [p["name"] for p in cfg["policies"]]
    seas, trajs = cfg["sea_states"], cfg["trajectories"]
    seeds = cfg["seeds"]
    by = {(r["policy"], r["sea_state"], r["trajectory"]): r for r in ev.records}
    b: list[Block] = [("h1", f"{cfg.get('env_id', 'ASVTracking-v1')} evaluation report")]
    b.append(("p", f"Command: `{command}`"))
    b.append(("p", f"{cfg['episodes']} episodes per (policy, sea state, trajectory), episode length "
                   f"{cfg['episode_s']:g} s, "
                   + ("held-out test" if cfg.get("split", "test") == "test" else "validation")
                   + f" seeds {seeds[0]} .. {seeds[-1]} ({cfg['seed_rule'].split(';')[0]}). Evaluation wall time "
                   f"{ev.wall_time_s:.1f} s (rollouts and statistics)."))
    for name, st in ev.solve_times.items():
        b.append(("p", f"Solve time of `{name}` per control step (one call for all {st['vehicles_mean']:.0f} "
                       f"vehicles of a vector env; wall clock, on a possibly loaded machine): mean "
                       f"{st['mean_ms']:.2f} ms, p99 {st['p99_ms']:.2f} ms over {st['steps']:.0f} steps; "
                       f"{st['per_vehicle_step_ms']:.3f} ms per vehicle-step."))
    rows = []
    for p in cfg["policies"]:
        extra = p.get("algo") or p.get("kind", "")
        rows.append([p["name"], p["source"], extra, str(p["env_kwargs"].get("action_mode", "rudder")),
                     ", ".join(f"{k}={v}" for k, v in p["env_kwargs"].items() if k != "action_mode") or "-"])
    b.append(("table", ["policy", "source", "kind", "action mode", "other interface kwargs"], rows, "left"))
    for note in ev.notes:
        b.append(("p", f"Note: {note}"))
    b.append(("p", "Versions: " + ", ".join(f"{k} {v}" for k, v in cfg["versions"].items()) + "."))
    if ev.leaderboard:
        b += leaderboard_blocks(ev)
    if figures.get("video"):
        v = ev.config.get("video", {})
        speed = v.get("playback_speedup", 10.0)
        caption = (f"One episode per policy, side by side, on the same seed ({ev.config.get('video_seed')}): "
                   f"{', '.join(names)} (left to right); " + ("real time." if speed == 1 else f"{speed:g}x real time."))
        # report.html plays the mp4; report.md shows the GIF and links the mp4
        b.append(("video", figures["video"], figures.get("video_mp4"), caption))
    b.append(("h2", "Method"))
    b += [("p", t) for t in METHOD_TEXT]
    b.append(("h2", "Summary"))
    for traj in trajs:
        for title, key, ci_key in (("RMS tracking error (m)", "rms_error_m", "rms_error_ci95"),
                                   ("RMS cross-track error (m)", "rms_cross_track_m", "rms_cross_track_ci95")):
            b.append(("h3", f"{title}, trajectory '{traj}': mean [95 % CI]"))
            b.append(("table", ["policy"] + [sea_label(s) for s in seas],
                      [[n] + [fmt_ci(by[(n, s, traj)], key, ci_key) for s in seas] for n in names]))
        if REFERENCE_POLICY in names and len(names) > 1:
            b.append(("h3", f"P(beats {REFERENCE_POLICY}) on a paired episode, trajectory '{traj}' [95 % CI]"))
            b.append(("table", ["policy"] + [sea_label(s) for s in seas],
                      [[n] + [fmt_ci(by[(n, s, traj)], "p_beats_lyapunov", "p_beats_lyapunov_ci95")
                              for s in seas] for n in names if n != REFERENCE_POLICY]))
        if len(seas) > 1:
            agg = aggregate_iqm(ev, traj)
            b.append(("h3", f"IQM of per-episode RMS tracking error over all sea states, trajectory '{traj}'"))
            b.append(("p", "Pooled over the sea states above; 95 % CI by stratified bootstrap (episodes resampled "
                           "within each sea state)."))
            b.append(("table", ["policy", "IQM RMS e (m) [95 % CI]"],
                      [[n, f"{_num(v, 2)} [{_num(lo, 2)}, {_num(hi, 2)}]"] for n, (v, lo, hi) in agg.items()]))
    b.append(("img", figures["rms"], "RMS tracking error (left) and RMS cross-track error (right) against sea "
                                     "state: mean over episodes with 95 % bootstrap CI, one line per policy over "
                                     "the WMO codes; named seas (paper, paper_consistent) are separate points."))
    sea, traj = ev.showcase_key
    b.append(("img", figures["episode"],
              f"Fig. 5 analogue: the episode with the median RMS error of "
              f"{REFERENCE_POLICY if REFERENCE_POLICY in names else names[0]} in sea state {sea_label(sea)}, "
              f"trajectory '{traj}', run by every policy (same seed): path (y vs x, NED: x north, y east) against "
              "the reference on top, heading against the reference heading, and the steering angle with its "
              "limits and total variation (TV) below; each row on one scale for all policies."))
    for traj in trajs:
        for s in seas:
            b.append(("h2", f"Sea state {sea_label(s)}, trajectory '{traj}'"))
            b.append(("h3", "Tracking error: mean [95 % CI]"))
            b.append(("table", ["policy"] + [c[0] for c in TRACK_COLS],
                      [[n] + [fmt_ci(by[(n, s, traj)], k, ck, d) for _, k, ck, d in TRACK_COLS] for n in names]))
            b.append(("h3", "Convergence and steering: mean [95 % CI]"))
            rows = []
            for n in names:
                r = by[(n, s, traj)]
                rows.append([n] + [fmt_ci(r, k, ck, d) for _, k, ck, d in CONTROL_COLS]
                            + [f"{_num(r['converged_fraction'], 2)}", f"{r['terminated']} / {r['episodes']}"])
            b.append(("table", ["policy"] + [c[0] for c in CONTROL_COLS] + ["converged (< 1 m)", "terminated"],
                      rows))
            b.append(("img", figures[("hist", s, traj)],
                      "Fig. 6 analogue: per-step tracking error (top) and cross-track error (bottom), sea state "
                      f"{sea_label(s)}, trajectory '{traj}', all episodes pooled: one histogram per policy on "
                      f"shared axes (thin black outline: {REFERENCE_POLICY}, the paper's law) and, right, every "
                      "policy as one line of the " + ("CCDF (logarithmic axes)" if log_hist else "ECDF")
                      + " (Okabe-Ito colours); dotted line: 0.5 m"
                      + ("; logarithmic count axis." if log_hist else ".")))
    return b


# ---------------------------------------------------------------------- rendering
def _md_cell(s: str) -> str:
    return str(s).replace("|", "\\|")


def render_markdown(blocks: Sequence[Block]) -> str:
    out: list[str] = []
    for blk in blocks:
        kind = blk[0]
        if kind in ("h1", "h2", "h3"):
            out.append("#" * int(kind[1]) + " " + blk[1])
        elif kind == "p":
            out.append(blk[1])
        elif kind == "pre":
            out.append("```\n" + blk[1] + "\n```")
        elif kind == "table":
            header, rows = blk[1], blk[2]
            align = "---" if len(blk) > 3 and blk[3] == "left" else "--:"
            lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |",
                     "|" + "|".join(["---"] + [align] * (len(header) - 1)) + "|"]
            lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
            out.append("\n".join(lines))
        elif kind == "img":
            out.append(f"![{blk[1]}]({blk[1]})\n\n*{blk[2]}*")
        elif kind == "video":
            link = f" Video: [{blk[2]}]({blk[2]})." if blk[2] else ""
            out.append(f"![{blk[1]}]({blk[1]})\n\n*{blk[3]}*{link}")
    return "\n\n".join(out) + "\n"


def _inline_html(s: str) -> str:
    s = re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(s, quote=False))
    return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", s)


CSS = ("body{font-family:system-ui,sans-serif;max-width:1300px;margin:2em auto;padding:0 1em;color:#222}"
       "table{border-collapse:collapse;margin:0.6em 0;font-size:0.85em}"
       "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}td:first-child,th:first-child{text-align:left}"
       "th{background:#f2f2f2}img{max-width:100%}figure{margin:1em 0}figcaption{font-size:0.9em;color:#444}"
       "code{background:#f4f4f4;padding:0 3px}table.left td{text-align:left}"
       # a number and its CI never split over two lines; a wide table scrolls instead
       "td{white-space:nowrap}div.scroll{overflow-x:auto;max-width:100%}")


def render_html(blocks: Sequence[Block], folder: Path) -> str:
    """HTML with every image inlined as a base64 data URI (self-contained)."""
    out = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\">",
           f"<title>{html.escape(blocks[0][1]) if blocks and blocks[0][0] == 'h1' else 'report'}</title>",
           f"<style>{CSS}</style></head><body>"]
    for blk in blocks:
        kind = blk[0]
        if kind in ("h1", "h2", "h3"):
            out.append(f"<{kind}>{_inline_html(blk[1])}</{kind}>")
        elif kind == "p":
            out.append(f"<p>{_inline_html(blk[1])}</p>")
        elif kind == "pre":
            out.append(f"<pre>{html.escape(blk[1])}</pre>")
        elif kind == "table":
            rows = ["<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in blk[1]) + "</tr>"]
            rows += ["<tr>" + "".join(f"<td>{_inline_html(str(c))}</td>" for c in row) + "</tr>" for row in blk[2]]
            cls = " class=\"left\"" if len(blk) > 3 and blk[3] == "left" else ""
            out.append(f"<div class=\"scroll\"><table{cls}>" + "".join(rows) + "</table></div>")
        elif kind == "img" or (kind == "video" and blk[2] is None):  # a video without its mp4 (no ffmpeg): the GIF
            data = base64.b64encode((folder / blk[1]).read_bytes()).decode("ascii")
            mime = "image/gif" if blk[1].endswith(".gif") else "image/png"
            out.append(f"<figure><img alt=\"{html.escape(blk[1])}\" src=\"data:{mime};base64,{data}\">"
                       f"<figcaption>{_inline_html(blk[-1])}</figcaption></figure>")
        elif kind == "video":
            data = base64.b64encode((folder / blk[2]).read_bytes()).decode("ascii")
            out.append(f"<figure><video controls muted loop autoplay playsinline style=\"max-width:100%\" "
                       f"src=\"data:video/mp4;base64,{data}\"></video>"
                       f"<figcaption>{_inline_html(blk[3])}</figcaption></figure>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def results_json(ev: Evaluation) -> str:
    """Deterministic JSON text (sorted config keys are not needed: insertion order is fixed)."""
    return json.dumps(ev.results(), indent=1, allow_nan=False) + "\n"


def write_report(ev: Evaluation, folder: str | Path, command: str = "python -m eval",
                 log_hist: bool = False, video: str | Path | None = None,
                 video_mp4: str | Path | None = None) -> dict[str, Path]:
    """Write results.json, the PNG figures, report.md and report.html into ``folder`` (must exist).

    ``log_hist``: the histograms get a logarithmic count axis (``python -m eval --log-hist``).
    ``video``: an animation already written into ``folder`` (``eval.video``), embedded in the report;
    ``video_mp4``: its mp4, played in report.html (report.md shows the GIF and links the mp4).
    """
    folder = Path(folder)
    (folder / "results.json").write_text(results_json(ev), encoding="utf-8")
    figures: dict[Any, str] = {"rms": "rms_vs_sea_state.png", "episode": "episode.png"}
    if video is not None:
        figures["video"] = Path(video).name
        figures["video_mp4"] = Path(video_mp4).name if video_mp4 is not None else None
    fig_rms_vs_sea(ev, folder / figures["rms"])
    fig_episode(ev, folder / figures["episode"])
    for traj in ev.config["trajectories"]:
        for s in ev.config["sea_states"]:
            name = f"histogram_{_slug(s)}_{_slug(traj)}.png"
            figures[("hist", s, traj)] = name
            fig_histogram(ev, s, traj, folder / name, log_count=log_hist)
    blocks = build_blocks(ev, figures, command, log_hist)
    (folder / "report.md").write_text(render_markdown(blocks), encoding="utf-8")
    (folder / "report.html").write_text(render_html(blocks, folder), encoding="utf-8")
    return {"results": folder / "results.json", "markdown": folder / "report.md", "html": folder / "report.html"}


__all__ = ["write_report", "results_json", "render_markdown", "render_html", "build_blocks", "fmt_ci"]
