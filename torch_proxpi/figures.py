"""Figures of the analysis suite (Figs. 3, 5-8) from results records; each returns the numbers it drew.

Conventions of the paper: mean +- 1 std as shaded bands, the 1/K single-rollout floor dotted,
a log axis for K, sigma / sigma_0 and alpha.
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

SUCCESS = 0.9  # a seed succeeds when its progress reaches this (no collision, at the goal)
SWEEPS = {  # results key -> (axis label, log axis)
    "rho": (r"interpolation coefficient $\rho$", False),
    "K": ("rollouts K", True),
    "sigma_scale": (r"$\sigma / \sigma_0$", True),
    "alpha": (r"proximal weight $\alpha$", True),
}


def pyplot():
    """matplotlib.pyplot on the file-only Agg backend (no screen needed), imported on first use."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path) -> Path:
    """PNG at ``path`` and a PDF beside it, then free the figure."""
    fig.savefig(path, dpi=130)
    fig.savefig(path.with_suffix(".pdf"))
    pyplot().close(fig)
    return path


def swept_parameters(records: list[dict]) -> list[str]:
    """The sweep keys that take more than one value within some (task, scheme)."""
    swept = []
    for key in SWEEPS:
        values = defaultdict(set)
        for r in records:
            values[(r["task"], r["scheme"])].add(r[key])
        if any(len(v) > 1 for v in values.values()):
            swept.append(key)
    return swept


def series(records: list[dict], key: str) -> dict[str, dict[str, list[tuple]]]:
    """{task: {scheme: [(value, mean, std, successes, seeds, ess_q25, ess_median, ess_q75, reset), ...] sorted}}."""
    out: dict = defaultdict(lambda: defaultdict(list))
    for r in records:
        if r[key] is None:
            continue
        q = r.get("ess_over_k_quartiles") or [np.nan] * 3
        successes = int(np.sum(np.asarray(r["progress"]) >= SUCCESS))
        out[r["task"]][r["scheme"]].append((r[key], r["progress_mean"], r["progress_std"], successes, r["seeds"], *q,
                                            r["reset_fraction"]))
    return {task: {s: sorted(points, key=lambda p: p[0]) for s, points in by_scheme.items()}
            for task, by_scheme in out.items()}


def transition_range(points: list[tuple]) -> tuple[float, float] | None:
    """(last value with every seed successful, first value with none), the shaded warm-start range of Fig. 3."""
    first_none = next((p[0] for p in points if p[3] == 0), None)
    if first_none is None:
        return None
    full_before = [p[0] for p in points if p[3] == p[4] and p[0] < first_none]
    return (max(full_before) if full_before else points[0][0]), first_none


def sweep_figure(records: list[dict], key: str, out: Path, labels: dict[str, str]) -> tuple[Path, dict]:
    """Progress vs the swept key per task (top row); for rho also ESS/K (bottom row, Fig. 3b)."""
    plt = pyplot()
    data = series(records, key)
    tasks = sorted(data)
    rows = 2 if key == "rho" else 1
    fig, axes = plt.subplots(rows, len(tasks), figsize=(4.2 * len(tasks), 3.2 * rows), squeeze=False)
    label, log_axis = SWEEPS[key]
    for column, task in enumerate(tasks):
        ax = axes[0][column]
        for scheme, points in data[task].items():
            x, mean, std = (np.array([p[i] for p in points], dtype=float) for i in range(3))
            line, = ax.plot(x, mean, marker="o", ms=3, label=labels.get(scheme, scheme))
            ax.fill_between(x, np.clip(mean - std, 0, 1), np.clip(mean + std, 0, 1), color=line.get_color(), alpha=0.2)
        if key == "rho" and "warmstart" in data[task]:
            shaded = transition_range(data[task]["warmstart"])
            if shaded is not None:
                ax.axvspan(*shaded, color="0.85", zorder=0, label="warm-start transition")
        ax.set(title=task, xlabel=label, ylabel="task progress", ylim=(-0.03, 1.03))
        if log_axis:
            ax.set_xscale("log", base=2 if key != "alpha" else 10)
        ax.grid(alpha=0.3)
        if rows == 2:
            ax = axes[1][column]
            for scheme, points in data[task].items():
                x = np.array([p[0] for p in points], dtype=float)
                q25, med, q75 = (np.array([p[i] for p in points], dtype=float) for i in (5, 6, 7))
                ax.errorbar(x, med, yerr=[med - q25, q75 - med], marker="o", ms=3, capsize=2,
                            label=labels.get(scheme, scheme))
            k = records[0]["K"]
            ax.axhline(1.0 / k, color="k", ls=":", lw=1, label=f"1/K = {1 / k:.3f}")
            ax.set(xlabel=label, ylabel=r"$\widehat{\mathrm{ESS}}/K$", yscale="log")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    if rows == 2:
        axes[1][0].legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out / f"sweep_{key}.png"), data


def ess_bars(records: list[dict], out: Path, labels: dict[str, str], order: list[str]) -> tuple[Path, dict]:
    """Fig. 8: ESS/K under the task cost alone and a common temperature, per scheme, OOD; GPC-CEM omitted."""
    plt = pyplot()
    by_task: dict = defaultdict(dict)
    for r in records:
        if r["ood"] and r["scheme"] != "gpc_cem" and r.get("task_ess_over_k_quartiles"):
            by_task[r["task"]][r["scheme"]] = (r["task_ess_over_k_quartiles"], r["K"])
    tasks = sorted(by_task)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks), 3.2), squeeze=False)
    numbers = {}
    for ax, task in zip(axes[0], tasks):
        schemes = [s for s in order if s in by_task[task]]
        q = np.array([by_task[task][s][0] for s in schemes])
        ax.bar(range(len(schemes)), q[:, 1], yerr=[q[:, 1] - q[:, 0], q[:, 2] - q[:, 1]], capsize=3, color="tab:blue")
        k = by_task[task][schemes[0]][1]
        ax.axhline(1.0 / k, color="k", ls="--", lw=1, label=f"1/K = {1 / k:.3f}")
        ax.set_xticks(range(len(schemes)), [labels.get(s, s) for s in schemes], rotation=45, ha="right", fontsize=8)
        ax.set(title=task, ylabel=r"$\widehat{\mathrm{ESS}}/K$ (task cost, common $\lambda$)")
        ax.legend(fontsize=8)
        numbers[task] = {s: by_task[task][s][0] for s in schemes}
    fig.tight_layout()
    return save_figure(fig, out / "ess_common_cost.png"), numbers
