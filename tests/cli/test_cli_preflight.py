"""Output paths and addresses are checked before any work: exit 2, one line, nothing written."""

import os
import socket
from pathlib import Path

import pytest

from dofscout.cli import main
from dofscout.cli.preflight import check_output_dir, check_output_file, check_ray_address
from dofscout.errors import ConfigError

os.environ.setdefault("MUJOCO_GL", "egl")


def _forbid(monkeypatch, *targets):
    """Make each target raise if called: the command must fail before its work."""

    def work(*_args, **_kwargs):
        raise AssertionError("the command started its work before checking its outputs")

    for target in targets:
        monkeypatch.setattr(target, work)


def _one_line_error(capsys, *needles):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("dofscout: error: "), err
    for needle in needles:
        assert needle in err[0], err
    assert "Traceback" not in err[0]
    return err[0]


def _closed_port():
    """A port on 127.0.0.1 that nothing listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def existing_file(tmp_path):
    path = tmp_path / "existing"
    path.write_text("not a directory\n")
    return path


# ---- the shared checks -------------------------------------------------------------------


def test_output_file_accepts_a_new_or_existing_file_in_a_writable_directory(tmp_path):
    assert check_output_file(tmp_path / "a.png", "--out", suffixes=(".png",)) == tmp_path / "a.png"
    (tmp_path / "b.txt").write_text("old")
    check_output_file(tmp_path / "b.txt", "--out")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.txt"]  # nothing written


@pytest.mark.parametrize(
    ("name", "needle"),
    [
        ("missing/x.png", "does not exist"),
        ("file/x.png", "is a file, not a directory"),
        ("dir", "is a directory"),
        ("x.avi", "allowed: .png"),
    ],
)
def test_output_file_refuses(tmp_path, name, needle):
    (tmp_path / "file").write_text("")
    (tmp_path / "dir.png").mkdir()
    path = tmp_path / ("dir.png" if name == "dir" else name)
    with pytest.raises(ConfigError, match=needle) as info:
        check_output_file(path, "--out", suffixes=(".png",))
    assert "\n" not in str(info.value) and "--out" in str(info.value)


def test_output_checks_refuse_an_unwritable_directory(monkeypatch, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    # Root may write anywhere whatever the mode: ask access(2) as a plain user would.
    real_access = os.access
    monkeypatch.setattr(
        "os.access", lambda p, mode: real_access(p, mode) and Path(p).resolve() != locked
    )
    with pytest.raises(ConfigError, match="not writable"):
        check_output_file(locked / "x.png", "--out")
    with pytest.raises(ConfigError, match="not writable"):
        check_output_dir(locked / "new", "--out")


def test_output_dir_accepts_an_existing_or_creatable_directory_and_creates_nothing(tmp_path):
    check_output_dir(tmp_path, "--out")
    check_output_dir(tmp_path / "a" / "b", "--out")
    assert not (tmp_path / "a").exists()


def test_output_dir_refuses_a_file_or_a_path_below_a_file(existing_file):
    with pytest.raises(ConfigError, match="is a file, not a directory"):
        check_output_dir(existing_file, "--out")
    with pytest.raises(ConfigError, match="is a file, not a directory"):
        check_output_dir(existing_file / "sub" / "dir", "--out")


def test_ray_address_accepts_a_listening_port():
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(1)
        port = server.getsockname()[1]
        check_ray_address(f"127.0.0.1:{port}", timeout=1.0)
        check_ray_address(f"ray://127.0.0.1:{port}", timeout=1.0)
    check_ray_address("auto")  # Ray's own discovery: not ours to check


def test_ray_address_refuses_a_closed_port_at_once():
    port = _closed_port()
    with pytest.raises(ConfigError, match="cannot connect") as info:
        check_ray_address(f"127.0.0.1:{port}", timeout=1.0)
    assert "\n" not in str(info.value) and f"127.0.0.1:{port}" in str(info.value)


@pytest.mark.parametrize(
    "address", ["127.0.0.1", "127.0.0.1:", ":6379", "127.0.0.1:abc", "127.0.0.1:0", "h:70000"]
)
def test_ray_address_refuses_malformed_addresses_without_connecting(monkeypatch, address):
    _forbid(monkeypatch, "socket.create_connection")
    with pytest.raises(ConfigError, match="--ray-address"):
        check_ray_address(address)


def test_ray_address_connect_is_bounded_by_the_timeout(monkeypatch):
    seen = {}

    def no_answer(address, timeout):
        seen["address"], seen["timeout"] = address, timeout
        raise TimeoutError

    monkeypatch.setattr("socket.create_connection", no_answer)
    with pytest.raises(ConfigError, match=r"no answer within 0.25 s"):
        check_ray_address("127.0.0.1:6379", timeout=0.25)
    assert seen == {"address": ("127.0.0.1", 6379), "timeout": 0.25}


# ---- the eight commands of issue 17 ------------------------------------------------------


def test_render_out_in_a_missing_directory(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.worlds.load_world", "dofscout.viz.render_scene")
    out = tmp_path / "nonexistent" / "dir" / "x.png"
    assert main(["render", "apartment", "--out", str(out)]) == 2
    _one_line_error(capsys, "--out", "does not exist")


def test_explore_out_an_existing_file(capsys, monkeypatch, existing_file):
    _forbid(
        monkeypatch,
        "dofscout.worlds.load_world",
        "dofscout.experiments.explore_job.run_explore_job",
    )
    assert main(["explore", "apartment", "--steps", "1", "--out", str(existing_file)]) == 2
    _one_line_error(capsys, "--out", "is a file, not a directory")
    assert existing_file.read_text() == "not a directory\n"


def test_fit_joint_q_out_in_a_missing_directory(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.perception.load_trajectory", "dofscout.perception.fit")
    traj = tmp_path / "door.txt"
    traj.write_text("0 0 0 0\n1 0.1 0 0\n2 0.2 0 0\n")
    q_out = tmp_path / "nonexistent" / "q.txt"
    assert main(["fit-joint", str(traj), "--q-out", str(q_out)]) == 2
    _one_line_error(capsys, "--q-out", "does not exist")


def test_plan_video_in_a_missing_directory(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.worlds.load_world")
    video = tmp_path / "nonexistent" / "v.mp4"
    assert main(["plan", "apartment", "--to", "door_left", "--video", str(video)]) == 2
    _one_line_error(capsys, "--video", "does not exist")


def test_render_belief_a_binary_file(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.worlds.load_world", "dofscout.viz.render_scene")
    belief = tmp_path / "belief.json"
    belief.write_bytes(bytes(range(256)) * 4)
    out = tmp_path / "x.png"
    assert main(["render", "apartment", "--out", str(out), "--belief", str(belief)]) == 2
    _one_line_error(capsys, str(belief), "not UTF-8")
    assert not out.exists()


def test_sweep_ray_address_nothing_listens(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.experiments.sweep.run_sweep")
    out = tmp_path / "sweep"
    address = f"127.0.0.1:{_closed_port()}"
    args = ["sweep", "toy:five", "--runs", "1", "--steps", "1", "--backend", "ray"]
    assert main([*args, "--ray-address", address, "--out", str(out)]) == 2
    _one_line_error(capsys, "--ray-address", address, "cannot connect")
    assert not out.exists()
    assert main([*args[:-2], "--ray-address", address, "--out", str(out)]) == 2
    _one_line_error(capsys, "only with --backend ray")


def test_sweep_out_an_existing_file(capsys, monkeypatch, existing_file):
    _forbid(monkeypatch, "dofscout.experiments.sweep.run_sweep")
    assert (
        main(["sweep", "toy:five", "--runs", "1", "--steps", "1", "--out", str(existing_file)]) == 2
    )
    _one_line_error(capsys, "--out", "is a file, not a directory")


def test_infer_dynamics_plot_in_a_missing_directory(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.cli.infer_dynamics.read_series", "dofscout.dynamics.infer")
    series = tmp_path / "q.txt"
    series.write_text("0 0\n0.1 0.05\n0.2 0.1\n")
    plot = tmp_path / "nonexistent" / "p.png"
    assert main(["infer-dynamics", str(series), "--plot", str(plot)]) == 2
    _one_line_error(capsys, "--plot", "does not exist")


# ---- the other commands' outputs ---------------------------------------------------------


def test_push_out_a_directory(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.worlds.load_world")
    assert main(["push", "apartment", "door_left", "--out", str(tmp_path)]) == 2
    _one_line_error(capsys, "--out", "is a directory")


def test_toy_out_below_a_file(capsys, monkeypatch, existing_file):
    _forbid(monkeypatch, "dofscout.worlds.toy.make_toy_world")
    assert main(["toy", "--runs", "1", "--steps", "1", "--out", str(existing_file / "run")]) == 2
    _one_line_error(capsys, "--out", "is a file, not a directory")
    assert existing_file.is_file()


def test_explore_video_in_a_missing_directory(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.worlds.load_world")
    video = tmp_path / "nonexistent" / "v.mp4"
    out = tmp_path / "run"
    assert main(["explore", "apartment", "--out", str(out), "--video", str(video)]) == 2
    _one_line_error(capsys, "--video", "does not exist")
    assert not out.exists()


def test_render_video_and_image_formats(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.worlds.load_world")
    args = ["render", "apartment", "--object", "door_left"]
    assert main([*args, "--out", str(tmp_path / "x.png"), "--video", str(tmp_path / "v.avi")]) == 2
    _one_line_error(capsys, "--video", "allowed: .mp4, .gif")
    assert main([*args, "--out", str(tmp_path / "x.txt"), "--video", str(tmp_path / "v.mp4")]) == 2
    _one_line_error(capsys, "--out", "allowed: .png")


def test_infer_dynamics_plot_format(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.dynamics.infer")
    series = tmp_path / "q.txt"
    series.write_text("0 0\n0.1 0.05\n")
    assert main(["infer-dynamics", str(series), "--plot", str(tmp_path / "p.xyz")]) == 2
    _one_line_error(capsys, "--plot", "allowed: .png")


def test_sweep_ray_address_from_the_environment(capsys, monkeypatch, tmp_path):
    _forbid(monkeypatch, "dofscout.experiments.sweep.run_sweep")
    address = f"127.0.0.1:{_closed_port()}"
    monkeypatch.setenv("RAY_ADDRESS", address)
    argv = ["sweep", "toy:five", "--runs", "1", "--backend", "ray", "--out", str(tmp_path / "s")]
    assert main(argv) == 2
    _one_line_error(capsys, "RAY_ADDRESS", address, "cannot connect")


@pytest.mark.parametrize("command", ["explore", "sweep"])
def test_a_negative_seed_is_refused_before_anything_runs(tmp_path, capsys, command):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main([command, "apartment", "--seed", "-5", "--out", str(out)])
    assert exc.value.code == 2
    assert "a seed is an integer ≥ 0, got -5" in capsys.readouterr().err
    assert not out.exists()


def test_an_episode_config_refuses_a_negative_seed():
    from dofscout.experiments.config import EpisodeConfig  # noqa: PLC0415

    with pytest.raises(ConfigError, match="seed and run must be integers ≥ 0"):
        EpisodeConfig(seed=-1)


def test_a_file_system_error_after_the_preflight_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    # As root, os.access passes /proc; the directory is refused only when made.
    def refuse(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "mkdir", refuse)
    code = main(["toy", "--steps", "1", "--runs", "1", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("dofscout: error:") and "Permission denied" in err[0]
