"""Sweeps: strategies × runs, one Parquet part per task, resumable, on any backend.

A task is one (strategy, run). Every task is a pure function of the sweep's
configuration and its own (strategy, run), so the same seeds give the same
records on every backend and in any order. Within one run every strategy
meets the same world randomness (common random numbers), so strategies
compare paired.

Layout of a sweep directory::

    DIR/config.json            the configuration (a rerun must match it)
    DIR/parts/<task>.parquet   one part per finished task, written aside then renamed
    DIR/steps.parquet          all parts, in task order
    DIR/summary.json, DIR/fig8_entropy.png, DIR/fig8_accuracy.png, DIR/report.md
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dofscout.errors import ConfigError
from dofscout.experiments.config import EpisodeConfig, WorldConfig, world_config_from_dict
from dofscout.experiments.environment import object_names
from dofscout.experiments.episode import run_episode
from dofscout.experiments.records import read_rows, write_json_atomic, write_parquet_atomic
from dofscout.progress import progress

__all__ = [
    "BACKENDS",
    "SweepConfig",
    "collect_rows",
    "iter_strategy_runs",
    "Task",
    "pending_tasks",
    "prepare_sweep_dir",
    "run_sweep",
    "run_task",
]

BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class SweepConfig:
    """Everything that fixes a sweep's numbers (not how it is executed).

    Attributes:
        world: the world (:func:`~dofscout.experiments.config.world_config`
            builds it from a target name).
        strategies: registry names.
        runs: runs per strategy, ≥ 1.
        steps: interactions per episode, ≥ 1.
        entropy: ``paper`` or ``chain``.
        seed: the seed of the whole sweep.
    """

    world: WorldConfig
    strategies: tuple[str, ...]
    runs: int
    steps: int
    entropy: str = "paper"
    seed: int = 0

    @property
    def target(self) -> str:
        """The world's registry name."""
        return self.world.target

    def episode(self, strategy: str, run: int) -> EpisodeConfig:
        """The configuration of one (strategy, run) episode."""
        return EpisodeConfig(
            world=self.world, strategy=strategy, steps=self.steps,
            entropy=self.entropy,  # type: ignore[arg-type]
            seed=self.seed, run=run,
        )  # fmt: skip

    def validate(self) -> None:
        """Raise a one-line ConfigError for any bad value (before anything is written)."""
        if not self.strategies:
            raise ConfigError("--strategies must name at least one strategy")
        if self.runs < 1:
            raise ConfigError(f"--runs must be ≥ 1, got {self.runs}")
        for name in self.strategies:
            self.episode(name, 0)
        if not object_names(self.world):
            raise ConfigError(f"scene {self.target!r}: no objects to explore")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form (what config.json holds)."""
        return {
            "world": self.world.to_dict(),
            "strategies": list(self.strategies),
            "runs": self.runs,
            "steps": self.steps,
            "entropy": self.entropy,
            "seed": self.seed,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SweepConfig:
        """Inverse of :meth:`to_dict`."""
        return cls(
            world=world_config_from_dict(d["world"]), strategies=tuple(d["strategies"]),
            runs=int(d["runs"]), steps=int(d["steps"]), entropy=str(d["entropy"]),
            seed=int(d["seed"]),
        )  # fmt: skip


@dataclass(frozen=True)
class Task:
    """One (strategy, run) of a sweep."""

    strategy: str
    run: int

    @property
    def key(self) -> str:
        """File-name-safe identifier of the task."""
        return f"{self.strategy}__run{self.run:04d}"


def all_tasks(config: SweepConfig) -> list[Task]:
    """Every task, run-major (so the first runs finish for every strategy first)."""
    return [Task(s, r) for r in range(config.runs) for s in config.strategies]


def run_task(config: SweepConfig, task: Task) -> list[dict[str, Any]]:
    """The rows of one task; a pure function of its arguments."""
    episode = run_episode(config.episode(task.strategy, task.run))
    return [{"run": task.run, "strategy": task.strategy, **r} for r in episode.rows]


def _run_and_write(config_dict: dict[str, Any], task: Task, parts: str) -> str:
    """Worker entry point: run one task and write its part atomically."""
    config = SweepConfig.from_dict(config_dict)
    rows = run_task(config, task)
    write_parquet_atomic(rows, Path(parts) / f"{task.key}.parquet")
    return task.key


def prepare_sweep_dir(config: SweepConfig, out: Path) -> None:
    """Create ``out`` or check that it holds this very configuration.

    A directory with another configuration is refused (naming the first
    field that differs) rather than mixed in. Leftover temporary files of a
    killed sweep are removed.
    """
    config_path = out / "config.json"
    wanted = config.to_dict()
    if config_path.exists():
        try:
            existing = json.loads(config_path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{config_path}: unreadable sweep configuration ({exc})") from None
        if existing != wanted:
            diff = sorted(
                k for k in wanted.keys() | existing.keys() if wanted.get(k) != existing.get(k)
            )
            raise ConfigError(
                f"{out} holds a sweep with another configuration ({', '.join(diff)} differ); "
                "use a new --out directory"
            )
    elif out.exists() and any(out.iterdir()):
        raise ConfigError(f"{out} exists and is not a sweep directory; use a new --out directory")
    (out / "parts").mkdir(parents=True, exist_ok=True)
    for stale in (out / "parts").glob(".*.tmp"):
        stale.unlink(missing_ok=True)
    if not config_path.exists():
        write_json_atomic(wanted, config_path)


def pending_tasks(config: SweepConfig, out: Path) -> list[Task]:
    """Tasks without a finished part in ``out``."""
    done = {p.stem for p in (out / "parts").glob("*.parquet")}
    return [t for t in all_tasks(config) if t.key not in done]


def _execute_local(
    config: SweepConfig, tasks: list[Task], out: Path, workers: int, quiet: bool
) -> None:
    parts = str(out / "parts")
    if workers <= 1:
        for task in progress(tasks, total=len(tasks), desc="tasks", quiet=quiet):
            _run_and_write(config.to_dict(), task, parts)
        return
    import multiprocessing as mp  # noqa: PLC0415
    from concurrent.futures import ProcessPoolExecutor, as_completed  # noqa: PLC0415

    # "spawn": MuJoCo, numba and OpenMP state do not survive fork safely.
    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(_run_and_write, config.to_dict(), t, parts) for t in tasks]
        for f in progress(as_completed(futures), total=len(futures), desc="tasks", quiet=quiet):
            f.result()


def _execute_ray(
    config: SweepConfig,
    tasks: list[Task],
    *,
    out: Path,
    workers: int,
    address: str | None,
    quiet: bool,
) -> None:
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray  # noqa: PLC0415
    except ImportError:
        raise ConfigError(
            "--backend ray needs the 'ray' extra: pip install 'dofscout[ray]'"
        ) from None
    started = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            ray.init(address=address, **kwargs)
        else:
            ray.init(num_cpus=max(workers, 1), **kwargs)
        started = True
    try:
        remote = ray.remote(max_retries=3, retry_exceptions=False)(_run_and_write)
        parts = str(out / "parts")
        refs = [remote.remote(config.to_dict(), t, parts) for t in tasks]
        pending = list(refs)
        bar = progress(range(len(refs)), total=len(refs), desc="tasks", quiet=quiet)
        ticks = iter(bar)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            ray.get(done)
            next(ticks, None)
        for _ in ticks:
            pass
    finally:
        if started:
            ray.shutdown()


def run_sweep(
    config: SweepConfig,
    out: Path,
    *,
    workers: int | None = None,
    backend: str = "local",
    ray_address: str | None = None,
    quiet: bool = False,
    finalize: Callable[[SweepConfig, Path, list[dict[str, Any]]], dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Run every pending task of the sweep, then write the combined records and summary.

    Args:
        config: the sweep.
        out: its directory (created, or resumed when it holds this config).
        workers: parallel tasks; default the number of cores.
        backend: ``local`` (in-process for one worker, else a process pool)
            or ``ray`` (a local Ray, or the cluster at ``ray_address``).
        ray_address: an existing Ray cluster to join.
        quiet: no progress bar.
        finalize: writes the summary, figures and report from all rows;
            default :func:`dofscout.experiments.sweep_report.write_sweep_outputs`.

    Returns:
        The summary.
    """
    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be ≥ 1, got {workers}")
    config.validate()
    prepare_sweep_dir(config, out)
    tasks = pending_tasks(config, out)
    n_workers = workers or os.cpu_count() or 1
    if tasks:
        if backend == "ray":
            _execute_ray(
                config, tasks, out=out, workers=n_workers, address=ray_address, quiet=quiet
            )
        else:
            _execute_local(config, tasks, out, min(n_workers, len(tasks)), quiet)
    rows = collect_rows(config, out)
    write_parquet_atomic(rows, out / "steps.parquet")
    if finalize is None:
        from dofscout.experiments.sweep_report import write_sweep_outputs  # noqa: PLC0415

        finalize = write_sweep_outputs
    return finalize(config, out, rows)


def collect_rows(config: SweepConfig, out: Path) -> list[dict[str, Any]]:
    """All parts' rows, in task order (independent of completion order)."""
    rows: list[dict[str, Any]] = []
    for task in sorted(all_tasks(config), key=lambda t: (t.strategy, t.run)):
        rows.extend(read_rows(out / "parts" / f"{task.key}.parquet"))
    return rows


def iter_strategy_runs(rows: Iterable[dict[str, Any]], strategy: str) -> list[dict[str, Any]]:
    """Rows of one strategy sorted by (run, step)."""
    return sorted(
        (r for r in rows if r["strategy"] == strategy), key=lambda r: (r["run"], r["step"])
    )
