"""The fine-tuning experiment's figure (finetune.png): before and after, and the learning curve (learning_curve.csv)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from torch_proxpi.finetune.loop import read_curve
from torch_proxpi.report.data import Run
from torch_proxpi.report.figures import pyplot, save_figure
from torch_proxpi.report.names import scheme_label, task_label

LOSS_LABEL = {"task_cost": "task cost of $U_{next}$ (gradient through ProxPI)",
              "weighted_objective": "weighted objective (gradient through ProxPI's weights)",
              "distill_actions": "distillation of executed actions",
              "distill_nominal": "distillation of $U_{next}$"}


def _bars(ax, ft: dict, names: list[tuple[str, str]]) -> None:
    """Before and after, each a (tuning, held-out) pair of bars per (who, split)."""
    width, x = 0.2, np.arange(len(names))
    for i, (condition, scores) in enumerate((("before", ft["before"]), ("after", ft["after"]))):
        for j, (seeds, hatch, alpha) in enumerate((("tune", None, 1.0), ("confirm", "//", 0.45))):
            means = [scores[seeds][w][split]["progress_mean"] for w, split in names]
            ax.bar(x - 0.4 + width * (2 * i + j + 0.5), means, width, color=f"C{i}", alpha=alpha, hatch=hatch,
                   label=f"{condition} tuning" if seeds == "tune" else None)
    ax.set_xticks(x, [f"{'prior alone' if w == 'prior_alone' else scheme_label(w)}\n{split.upper()}"
                      for w, split in names])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("progress (solid: tuning seeds, hatched: held-out)")
    ax.grid(axis="y", alpha=0.3)


def _curve(ax, rows: list[dict], scheme: str) -> None:
    """Held-out progress against the iteration, the training loss (scaled by its first value) beside it."""
    for i, (column, label) in enumerate((("prior_alone_ood", "prior alone OOD"), ("prior_alone_id", "prior alone ID"),
                                         (f"{scheme}_ood", f"{scheme_label(scheme)} OOD"))):
        points = [(row["iteration"], row[column]) for row in rows if row.get(column) is not None]
        if points:
            ax.plot(*zip(*points), "o-", color=f"C{i + 2}", label=label)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("iteration")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel("held-out progress")
    losses = [(row["iteration"], row["loss"]) for row in rows if row.get("loss") is not None]
    if losses:
        twin = ax.twinx()
        its, values = zip(*losses)
        twin.plot(its, np.asarray(values) / values[0], "k--", alpha=0.6, label="loss / first")
        twin.set_ylabel("training loss / its first value")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)


def finetune_figure(record: dict, curve: list[dict], path: Path) -> Path:
    """(a) the prior alone and (b) each scheme with it, before and after; (c) the learning curve."""
    plt = pyplot()
    ft = record["finetune"]
    who = ["prior_alone", ft["scheme"], *ft["compare"]]
    cells = [(w, split) for w in who for split in ("id", "ood")]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), gridspec_kw={"width_ratios": [1.2, 2.2, 1.6]})
    _bars(axes[0], ft, cells[:2])
    _bars(axes[1], ft, cells[2:])
    _curve(axes[2], curve, ft["scheme"])
    axes[0].set_title("(a) prior alone")
    axes[1].set_title("(b) controllers with the prior")
    axes[2].set_title("(c) learning curve (held-out seeds)")
    handles, labels = axes[1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False)
    fig.suptitle(f"Fine-tuning the {record['prior'].split('+')[0]} prior on {task_label(record['task'])} (OOD) "
                 f"with {LOSS_LABEL.get(ft['loss'], ft['loss'])}, rehearsal {ft['rehearsal']}")
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    return save_figure(fig, path)


def finetune_lines(runs: list[Run], out: Path) -> list[str]:
    """report.md's lines for ``+experiment=finetune`` runs: one figure each (finetune.png when there is one run)."""
    tuned = [run for run in runs if "finetune" in run.record]
    lines = []
    for i, run in enumerate(tuned):
        name = "finetune.png" if len(tuned) == 1 else f"finetune_{run.record['task']}_{i}.png"
        ft = run.record["finetune"]
        curve_file = run.folder / ft["curve_file"]
        curve = read_curve(curve_file) if curve_file.is_file() else ft["curve"]
        path = finetune_figure(run.record, curve, out / name)
        lines.append(f"- `{path.name}` (and .pdf): fine-tuning the {run.record['task']} prior with {ft['loss']} "
                     f"({ft['iterations']} iterations, rehearsal {ft['rehearsal']}), held-out seeds "
                     f"{ft['confirm_seeds'][0]}..{ft['confirm_seeds'][1]}: prior alone OOD "
                     f"{ft['prior_alone_ood_before']:.3f} -> {ft['prior_alone_ood_after']:.3f}, ID "
                     f"{ft['prior_alone_id_before']:.3f} -> {ft['prior_alone_id_after']:.3f} (tuning seeds OOD "
                     f"{ft['tune']['prior_alone_ood_before']:.3f} -> {ft['tune']['prior_alone_ood_after']:.3f})")
    return lines + ([""] if lines else [])
