"""Fuzzed CLI values: exit 0, or exit 2 with one error line; a refused run leaves nothing behind."""

import tempfile
from pathlib import Path

from hypothesis import example, given, settings
from hypothesis import strategies as st

_numbers = ["0", "1", "-1", "0.1", "nan", "inf", "-inf", "1e300", "x", ""]
_counts = ["1", "2", "0", "-1", "x", "1.5"]
_seeds = ["0", "7", "-1", "x", "123456789012345678901234567890"]


def _options(**choices):
    """Strategy: a dict of option → value, each option present or not."""
    pairs = [
        st.one_of(st.none(), st.sampled_from(values).map(lambda v, n=name: (f"--{n}", v)))
        for name, values in choices.items()
    ]
    return st.tuples(*pairs).map(lambda kv: dict(p for p in kv if p is not None))


def _argv(options):
    return [arg for pair in options.items() for arg in pair]


_toy = _options(
    world=["five", "wall-and-door", "random:3", "random:0", "random:x", "bogus", ""],
    noise=_numbers,
    strategies=["eig", "random,eig", ",", "bogus", "eig,eig", "oracle"],
    entropy=["paper", "chain", "bogus"],
    **{"theta-sd": _numbers},
    seed=_seeds,
)


@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(
    options=_toy,
    runs=st.sampled_from(_counts),
    steps=st.sampled_from(_counts),
    command=st.sampled_from(["toy", "sweep"]),
)
@example(options={"--world": "five"}, runs="1", steps="2", command="sweep")
def test_toy_and_sweep_values(options, runs, steps, command, cli, listing):  # noqa: PLR0917 - drawn values and fixtures
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        common = ["--runs", runs, "--steps", steps, "--out", str(out), "--quiet"]
        if command == "sweep":  # the toy world is the target; no --theta-sd
            world = options.pop("--world", "five")
            options.pop("--theta-sd", None)
            argv = ["sweep", f"toy:{world}", "--workers", "1", *common, *_argv(options)]
        else:
            argv = ["toy", *common, *_argv(options)]
        code, _, err = cli(argv)
        if code == 2:
            assert listing(Path(tmp)) == [], err  # refused before anything was written
        else:
            assert (out / "summary.json").is_file()


@settings(max_examples=20, deadline=None, derandomize=True, database=None)
@given(
    options=_options(force=_numbers, duration=["0.1", "0.05", "0", "-1", "nan", "inf", "x"],
                     seed=_seeds, agent=["ball", "bogus"], exclude=["", "door", "wall"]),
    target=st.sampled_from(["door", "nothing", ""]),
)  # fmt: skip
@example(options={}, target="door")
@example(options={"--force": "inf"}, target="door")
def test_push_values(options, target, cli, listing):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "push.txt"
        code, _, err = cli(["push", "wall-and-door", target, "--out", str(out), *_argv(options)])
        assert listing(Path(tmp)) == ([] if code == 2 else ["push.txt"]), err


@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(
    options=_options(dt=["0.0333333", "0.1", *_numbers], **{"noise-max": _numbers},
                     samples=["64", "0", "-1", "x"], seed=_seeds),
)  # fmt: skip
def test_infer_dynamics_values(options, cli, listing):
    with tempfile.TemporaryDirectory() as tmp:
        series = Path(tmp) / "q.txt"
        q = [min(0.02 * i, 0.5) for i in range(40)]
        series.write_text("".join(f"{i / 30:.6f} {x}\n" for i, x in enumerate(q)))
        cli(["infer-dynamics", str(series), "--json", *_argv(options)])
        assert listing(Path(tmp)) == ["q.txt"]
