"""``python -m eval --tasks``: every task runs one short episode per policy; the reports say which
task they are, and a policy whose action mode a task does not use is left out with a note."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

pytest.importorskip("osqp")

from asv_gym.tasks import TASK_NAMES, get_task  # noqa: E402
from eval.__main__ import main  # noqa: E402

POLICIES = ["lyapunov", "los_pid", "mpc", "ppo"]


@pytest.fixture(scope="module")
def all_tasks(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("tasks") / "bench"
    rc = main(["--tasks", *TASK_NAMES, "--policies", *POLICIES, "--episodes", "1", "--episode-s", "35",
               "--out", str(out), "--no-progress"])
    assert rc == 0
    return out


def test_every_task_has_its_report_and_results(all_tasks: Path) -> None:
    index = json.loads((all_tasks / "results.json").read_text())
    assert list(index["tasks"]) == list(TASK_NAMES)
    for name in TASK_NAMES:
        res = json.loads((all_tasks / name / "results.json").read_text())
        task = get_task(name)
        assert res["config"]["task"] == task.to_dict()
        assert res["config"]["sea_states"] == list(task.sea_states)
        assert res["config"]["trajectories"] == list(task.trajectories)
        combos = {(r["sea_state"], r["trajectory"]) for r in res["results"]}
        assert combos == {(s, t) for s in task.sea_states for t in task.trajectories}
        assert res["leaderboard"]["headline_metric"] == ("steady_rms_control_error_m" if name == "paper_platform"
                                                         else "steady_rms_error_m")
        for row in res["leaderboard"]["rows"].values():  # 35 s episodes: a 5 s steady window
            assert row["steady_rms_error_m"]["mean"] is not None
        md = (all_tasks / name / "report.md").read_text()
        assert f"## Leaderboard: task `{name}`" in md and "not a citable task result" in md
    assert "## Leaderboard: task `hover`" in (all_tasks / "report.md").read_text()


def test_rudder_only_agents_skip_the_hover_task(all_tasks: Path) -> None:
    res = json.loads((all_tasks / "hover" / "results.json").read_text())
    assert [p["name"] for p in res["config"]["policies"]] == ["lyapunov", "los_pid", "mpc"]
    assert all(p["env_kwargs"]["action_mode"] == "rudder_thrust" for p in res["config"]["policies"])
    md = (all_tasks / "hover" / "report.md").read_text()
    assert "ppo (trained with {'action_mode': 'rudder', 'reference_timing': 'hull'}) is not evaluated on task " \
        "'hover', which sets {'action_mode': 'rudder_thrust', 'reference_timing': 'clock'}" in md
    line = json.loads((all_tasks / "line" / "results.json").read_text())
    assert [p["name"] for p in line["config"]["policies"]] == POLICIES
    # the hover task's energy differs between policies: they set the thrust
    energy = {n: r["propulsive_energy_kj"]["mean"] for n, r in res["leaderboard"]["rows"].items()}
    assert len({round(v, 3) for v in energy.values()}) == 3


def test_sensor_tasks_report_control_and_true_errors_apart(all_tasks: Path) -> None:
    res = json.loads((all_tasks / "paper_platform" / "results.json").read_text())
    for r in res["results"]:
        assert r["steady_rms_control_error_m"] != r["steady_rms_error_m"]  # a 2.5 m CEP GPS: not equal
    ideal = json.loads((all_tasks / "line" / "results.json").read_text())
    for r in ideal["results"]:
        assert r["steady_rms_control_error_m"] == r["steady_rms_error_m"]  # no sensors: the same


def test_paper_task_starts_from_the_papers_initial_condition(all_tasks: Path) -> None:
    res = json.loads((all_tasks / "paper" / "results.json").read_text())
    for r in res["results"]:
        x0, y0, psi0 = r["per_episode"]["initial_state"][0]
        assert (x0, y0) == pytest.approx((0.0, 10.0)) and psi0 == pytest.approx(0.17453292519943295)


@pytest.mark.parametrize("argv, message", [
    (["--tasks", "lines"], "unknown task 'lines'"),
    (["--tasks", "line", "line"], "a task is given twice"),
    (["--tasks", "line", "--sea-states", "3"], "--tasks fix their sea states"),
    (["--tasks", "hover", "--policies", "ppo"], "no policy of ['ppo'] can run task 'hover'"),
    (["--tasks", "line", "hover", "--policies", "ppo"], "no policy of ['ppo'] can run task 'hover'"),
])
def test_bad_task_arguments_exit_2_and_write_nothing(argv, message, tmp_path, capsys) -> None:
    out = tmp_path / "r"
    assert main([*argv, "--out", str(out), "--episodes", "1", "--episode-s", "2", "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_video_is_written_and_embedded(tmp_path: Path) -> None:
    pytest.importorskip("imageio")
    import imageio.v3 as iio

    out = tmp_path / "v"
    assert main(["--tasks", "line", "--policies", "lyapunov", "los_pid", "--episodes", "1", "--episode-s", "6",
                 "--video", "--out", str(out), "--no-progress"]) == 0
    frames = iio.imread(out / "episode.gif", index=None)
    assert frames.shape[0] == 7  # t = 0, 1, ..., 6 s
    assert frames.shape[2] == 2 * frames.shape[1]  # two square panels side by side
    assert not (frames[:, :, : frames.shape[1]] == frames[:, :, frames.shape[1]:]).all()  # two policies differ
    html = (out / "report.html").read_text()
    res = json.loads((out / "results.json").read_text())
    assert res["config"]["video"]["seed"] == res["config"]["seeds"][0]
    if importlib.util.find_spec("imageio_ffmpeg") is None:
        assert "data:image/gif;base64," in html
        return
    # the mp4: same episode, same panels, played in report.html; the GIF stays in report.md
    mp4 = iio.imread(out / "episode.mp4", index=None, plugin="FFMPEG")
    assert mp4.shape[1:] == frames.shape[1:3] + (3,) and len(mp4) == 7
    assert iio.immeta(out / "episode.mp4", plugin="FFMPEG")["fps"] == 10  # 10x: a simulated second per frame
    assert "<video" in html and "data:video/mp4;base64," in html and "data:image/gif" not in html
    md = (out / "report.md").read_text()
    assert "![episode.gif](episode.gif)" in md and "(episode.mp4)" in md


def test_real_time_video_has_a_frame_per_control_step(tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v3 as iio

    out = tmp_path / "rt"
    assert main(["--tasks", "line", "--policies", "los_pid", "--episodes", "1", "--episode-s", "3",
                 "--video", "--video-speed", "1", "--out", str(out), "--no-progress"]) == 0
    assert len(iio.imread(out / "episode.mp4", index=None, plugin="FFMPEG")) == 31  # every 0.1 s step and t = 0
    assert iio.immeta(out / "episode.mp4", plugin="FFMPEG")["fps"] == 10
    assert iio.imread(out / "episode.gif", index=None).shape[0] == 4  # the GIF: t = 0, 1, 2, 3 s
    assert "real time." in (out / "report.md").read_text()


@pytest.mark.parametrize(("argv", "message"), [
    (["--video", "--video-speed", "0.5"], "video speed-up 0.5 must be a number in [1, 100]"),
    (["--video", "--video-speed", "nan"], "video speed-up nan must be a number in [1, 100]"),
    (["--video-speed", "2"], "--video-speed needs --video"),
])
def test_bad_video_speed_exits_2(argv, message, tmp_path: Path, capsys) -> None:
    out = tmp_path / "bad"
    assert main(["--tasks", "line", "--episodes", "1", *argv, "--out", str(out), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_validation_split_uses_the_validation_seeds(tmp_path: Path) -> None:
    from asv_gym.seeds import TEST_SEED_START, VALIDATION_SEED_START

    out = tmp_path / "val"
    assert main(["--tasks", "line", "--policies", "los_pid", "--episodes", "2", "--episode-s", "3", "--validation",
                 "--out", str(out), "--no-progress"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["config"]["split"] == "validation"
    assert res["config"]["seeds"] == [VALIDATION_SEED_START + 10_000, VALIDATION_SEED_START + 10_001]
    assert all(s < TEST_SEED_START for s in res["config"]["seeds"])
    assert "not the held-out test seeds" in (out / "report.md").read_text()
