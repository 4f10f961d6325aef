"""The report's plots (matplotlib, PNG): force over time, success over episodes, learning curves."""

from __future__ import annotations

import numpy as np

from sonobot.control.safety import SafetyConfig
from sonobot.env.task import SuccessConfig


def _figure(size=(7.5, 3.0)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt, *plt.subplots(figsize=size)


def _save(plt, fig, path):
    """Save the figure as PNG to `path` (a file name or a binary buffer) and return `path`."""
    fig.tight_layout()
    fig.savefig(path, dpi=100, format="png")
    plt.close(fig)
    return path


def force_plot(path, times, forces, desired=None, title: str = "",
               band: tuple[float, float] = (SuccessConfig.min_force, SuccessConfig.max_force),
               limit: float = SafetyConfig.force_limit):
    """Normal force (N) over time (s) of one or more episodes (`times`, `forces`: one array per
    episode; `desired`: the desired normal force of each, or None) with the safe band and the
    hard limit."""
    plt, fig, ax = _figure()
    ax.axhspan(*band, color="g", alpha=0.12, label=f"safe band {band[0]:g}-{band[1]:g} N")
    ax.axhline(limit, color="r", lw=0.9, label=f"hard limit {limit:g} N")
    many = len(forces) > 3
    for k, (t, f) in enumerate(zip(times, forces)):
        ax.plot(t, f, lw=0.6 if many else 1.3, alpha=0.35 if many else 1.0, color="C0", label="measured" if k == 0 else None)
    for k, (t, f) in enumerate(zip(times, desired or ())):
        ax.plot(t, f, lw=0.6 if many else 1.0, alpha=0.35 if many else 0.9, color="C1", ls="--", label="desired" if k == 0 else None)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("normal force (N)")
    ax.set_ylim(-0.5, max(limit + 2.0, 22.0))
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left", ncol=4)
    return _save(plt, fig, path)


def success_plot(path, success, title: str = ""):
    """Each episode's success (1/0 markers) and the running success rate, over the episodes."""
    s = np.asarray(success, dtype=float)
    if s.size == 0:
        raise ValueError("success_plot needs at least one episode")
    plt, fig, ax = _figure((7.5, 2.6))
    k = np.arange(s.size)
    ax.scatter(k, s, s=10, c=np.where(s > 0, "tab:green", "tab:red"), label="episode (1: success)")
    ax.plot(k, np.cumsum(s) / (k + 1), color="k", lw=1.2, label="running success rate")
    ax.set_xlabel("episode")
    ax.set_ylabel("success")
    ax.set_ylim(-0.08, 1.08)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    return _save(plt, fig, path)


def learning_curve_plot(path, curves: dict[str, tuple[np.ndarray, np.ndarray]], title: str = "",
                        ylabel: str = ""):
    """Curves over training steps: {name: (timesteps, values)}, each on the shared axes."""
    if not curves:
        raise ValueError("learning_curve_plot needs at least one curve")
    plt, fig, ax = _figure()
    for name, (steps, values) in curves.items():
        ax.plot(steps, values, lw=1.2, label=name)
    ax.set_xlabel("PPO environment steps")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    return _save(plt, fig, path)


def rolling_mean(values, window: int) -> np.ndarray:
    """Mean of the last `window` values at each point (fewer at the start).

    >>> rolling_mean([0, 1, 1, 0], 2).tolist()
    [0.0, 0.5, 1.0, 0.5]
    """
    v = np.asarray(values, dtype=float)
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window!r}")
    c = np.cumsum(np.insert(v, 0, 0.0))
    k = np.arange(1, v.size + 1)
    lo = np.maximum(k - window, 0)
    return (c[k] - c[lo]) / (k - lo)
