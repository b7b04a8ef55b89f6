"""The paper's Fig. 5: observed series, the model's prediction, the ground truth.

Plotting only reads results; it builds a matplotlib Figure without pyplot so
that it works headless and leaves no global state behind.
"""

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from dofscout.dynamics.posterior import DynamicsPosterior

__all__ = ["fit_figure", "save_fit_figure"]

FloatArray = NDArray[np.float64]


def fit_figure(
    obs: FloatArray,
    posterior: DynamicsPosterior,
    *,
    truth: FloatArray | None = None,
    truth_dt: float | None = None,
    use: str = "map",
    unit: str = "rad or m",
) -> Figure:
    """Draw Fig. 5: observed (blue), predicted by the posterior (red), truth (green).

    Args:
        obs: shape (n,), the observed series [rad or m], sampled every
            ``posterior.dt``; NaN samples are left out of the plot.
        posterior: the inference result; its MAP (or mean) is simulated.
        truth: shape (k,), the noise-free series, if known.
        truth_dt: its sample interval [s]; ``posterior.dt`` if ``None``.
        use: ``"map"`` or ``"mean"``, which parameters to simulate.
        unit: label of the joint coordinate's unit.

    Returns:
        The figure (one axes).
    """
    dt = posterior.dt
    t = np.arange(obs.shape[0]) * dt
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(t, obs, ".", color="tab:blue", markersize=3, label="observed")
    if truth is not None:
        # Wide and underneath, so that the model's curve stays visible on top.
        t_truth = np.arange(truth.shape[0]) * (dt if truth_dt is None else truth_dt)
        ax.plot(
            t_truth, truth, "-", color="tab:green", linewidth=3.0, alpha=0.5, label="ground truth"
        )
    prediction = posterior.predict(obs.shape[0], use=use)
    ax.plot(t, prediction, "-", color="tab:red", linewidth=1.2, label=f"model ({use})", zorder=3)
    lower, upper, friction = posterior.mean
    ax.set_title(
        f"L = {lower:.3f}, U = {upper:.3f}, F = {friction:.3f} (posterior means)", fontsize=9
    )
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel(f"joint coordinate [{unit}]")
    ax.legend(loc="best", fontsize=8)
    return fig


def save_fit_figure(
    path: str | Path,
    obs: FloatArray,
    posterior: DynamicsPosterior,
    *,
    truth: FloatArray | None = None,
    truth_dt: float | None = None,
    use: str = "map",
) -> Path:
    """Draw :func:`fit_figure` and write it to ``path`` (format from the suffix)."""
    out = Path(path)
    fig = fit_figure(obs, posterior, truth=truth, truth_dt=truth_dt, use=use)
    fig.savefig(out, dpi=150)
    return out
