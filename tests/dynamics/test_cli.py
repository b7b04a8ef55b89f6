"""``dofscout infer-dynamics``: JSON summary, Fig. 5, file formats, bad input."""

import json

import numpy as np
import pytest

from dofscout.cli import main
from dofscout.dynamics import synthetic_series

DT = 1.0 / 30.0


@pytest.fixture(scope="module")
def door(tmp_path_factory):
    rng = np.random.default_rng(20)
    obs, truth = synthetic_series(
        -0.4, 0.5, 1.0, p0=0.0, v0=1.3, n=90, dt=DT, noise_sd=0.002, rng=rng
    )
    d = tmp_path_factory.mktemp("door")
    np.savetxt(d / "q.txt", obs)
    np.savetxt(d / "truth.txt", truth)
    t = np.arange(obs.size) * DT + 5.0
    keep = np.ones(obs.size, bool)
    keep[30:33] = False  # a gap: three missing samples
    np.savetxt(d / "tq.txt", np.column_stack([t[keep], obs[keep]]))
    return d


def test_json_summary_and_figure(door, capsys):
    fig = door / "fig5.png"
    code = main(
        [
            "infer-dynamics",
            str(door / "q.txt"),
            "--dt",
            str(DT),
            "--json",
            "--plot",
            str(fig),
            "--truth",
            str(door / "truth.txt"),
            "--seed",
            "3",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("F", "L", "U"):
        assert set(out[key]) == {"mean", "sd", "q05", "q95"}
        assert out[key]["q05"] <= out[key]["mean"] <= out[key]["q95"]
    assert out["U"]["mean"] == pytest.approx(0.5, abs=5e-3)
    assert out["F"]["mean"] == pytest.approx(1.0, rel=0.05)
    assert out["ess_min"] > 100 and 0 < out["acceptance"] < 1 and out["seconds"] > 0
    # An undamped synthetic door: the default sampler itself, no damping read
    # (the damping rate is marginalised: a few draws at a slight rate).
    assert out["sampler"] == "laplace_is" and set(out["damping"]) == {"mean", "sd"}
    assert out["damping"]["mean"] < 0.01 and out["damping"]["sd"] < 0.05
    assert fig.stat().st_size > 10_000
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_time_column_with_gap_and_samples(door, capsys):
    code = main(["infer-dynamics", str(door / "tq.txt"), "--json", "--samples", "960"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_obs"] == 87  # 90 samples, 3 missing
    assert out["samples"] == 960
    assert out["U"]["mean"] == pytest.approx(0.5, abs=5e-3)


def test_table_output(door, capsys):
    assert main(["infer-dynamics", str(door / "q.txt"), "--dt", str(DT)]) == 0
    text = capsys.readouterr().out
    assert text.splitlines()[1].startswith("L") and "ess_min" in text


@pytest.mark.parametrize(
    ("content", "args", "message"),
    [
        ("0.1\nabc\n", ["--dt", "0.03"], ":2: expected 1 or 2 numbers"),
        ("0.1\n0.2 0.3\n", ["--dt", "0.03"], "same 1 or 2 columns"),
        ("0.1\n0.2\n", [], "needs --dt"),
        ("0 0.1\n0.01 0.2\n0.035 0.3\n", [], "not on a grid"),
        ("0.1\n", ["--dt", "0.03"], "at least 2 finite samples"),
        ("", ["--dt", "0.03"], "no samples"),
        ("0.1\n0.2\n", ["--dt", "-1"], "--dt"),
        ("0.1\n0.2\n", ["--dt", "0.03", "--samples", "5"], "--samples"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, content, args, message):
    path = tmp_path / "bad.txt"
    path.write_text(content)
    assert main(["infer-dynamics", str(path), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("dofscout: error:") and message in err and "\n" not in err


def test_missing_file_exit_2(tmp_path, capsys):
    assert main(["infer-dynamics", str(tmp_path / "none.txt"), "--dt", "0.03"]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_noise_beyond_the_prior_warns_in_one_line_and_noise_max_widens_it(tmp_path, capsys):
    rng = np.random.default_rng(3)
    obs, _ = synthetic_series(-0.3, 0.4, 1.2, p0=0.0, v0=0.8, n=60, dt=DT, noise_sd=0.3, rng=rng)
    path = tmp_path / "noisy.txt"
    np.savetxt(path, obs)
    assert main(["infer-dynamics", str(path), "--dt", str(DT), "--json"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("dofscout: warning: q: the series' noise sd") and err.count("\n") == 1
    assert main(["infer-dynamics", str(path), "--dt", str(DT), "--json", "--noise-max", "1"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["infer-dynamics", str(path), "--dt", str(DT), "--noise-max", "0"]) == 2
    assert "--noise-max" in capsys.readouterr().err
