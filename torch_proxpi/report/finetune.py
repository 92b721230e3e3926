"""The fine-tuning experiment's figure (finetune.png): progress before and after each loss, and the loss while tuning."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from torch_proxpi.report.data import Run
from torch_proxpi.report.figures import pyplot, save_figure
from torch_proxpi.report.names import scheme_label, task_label

LOSS_LABEL = {"task_cost": "gradient through ProxPI (task cost of $U_{next}$)",
              "distill_actions": "distillation of executed actions",
              "distill_nominal": "distillation of $U_{next}$ (no gradient through ProxPI)"}


def finetune_figure(record: dict, path: Path) -> Path:
    """Three panels: (a) the prior alone, (b) each scheme with the prior, per split and condition, on the
    tuning and confirmation seeds; (c) the fine-tuning loss per replan, each loss scaled by its first value."""
    plt = pyplot()
    ft = record["finetune"]
    who = ["prior_alone", ft["scheme"], *ft["compare"]]
    conditions = [("before", ft["before"])] + [(loss, ft["after"][loss]) for loss in ft["losses"]]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), gridspec_kw={"width_ratios": [1.3, 2.2, 1.2]})
    cells = [(w, split) for w in who for split in ("id", "ood")]
    for ax, names in ((axes[0], cells[:2]), (axes[1], cells[2:])):
        width = 0.8 / (2 * len(conditions))  # a (tuning, confirmation) pair of bars per condition
        x = np.arange(len(names))
        for i, (condition, scores) in enumerate(conditions):
            label = "before tuning" if condition == "before" else LOSS_LABEL.get(condition, condition)
            for j, (seeds, hatch, alpha) in enumerate((("tune", None, 1.0), ("confirm", "//", 0.45))):
                means = [scores[seeds][w][split]["progress_mean"] for w, split in names]
                ax.bar(x - 0.4 + width * (2 * i + j + 0.5), means, width, color=f"C{i}", alpha=alpha, hatch=hatch,
                       label=label if seeds == "tune" else None)
        ax.set_xticks(x, [f"{'prior alone' if w == 'prior_alone' else scheme_label(w)}\n{split.upper()}"
                          for w, split in names])
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("progress (solid: tuning seeds, hatched: confirmation)")
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_title("(a) prior alone")
    axes[1].set_title("(b) controllers with the prior")
    for i, loss in enumerate(ft["losses"]):
        values = np.asarray(ft["history"][loss]["loss"], dtype=float)
        window = max(1, len(values) // 20)
        smooth = np.convolve(values, np.ones(window) / window, mode="valid")
        axes[2].plot(smooth / smooth[0], color=f"C{i + 1}", label=LOSS_LABEL.get(loss, loss))
    axes[2].set_xlabel("replan while tuning")
    axes[2].set_ylabel("loss / its initial value (running mean)")
    axes[2].set_title("(c) fine-tuning loss")
    axes[2].grid(alpha=0.3)
    handles, labels = axes[1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False)
    fig.suptitle(f"Fine-tuning the {record['prior'].split('+')[0]} prior online on {task_label(record['task'])} (OOD)")
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    return save_figure(fig, path)


def finetune_lines(runs: list[Run], out: Path) -> list[str]:
    """report.md's lines for ``+experiment=finetune`` runs: one figure each (finetune.png when there is one run)."""
    tuned = [run for run in runs if "finetune" in run.record]
    lines = []
    for i, run in enumerate(tuned):
        name = "finetune.png" if len(tuned) == 1 else f"finetune_{run.record['task']}_{i}.png"
        path = finetune_figure(run.record, out / name)
        ft = run.record["finetune"]
        lines.append(f"- `{path.name}` (and .pdf): fine-tuning the {run.record['task']} prior with {ft['loss']}: "
                     f"prior alone OOD {ft['prior_alone_ood_before']:.3f} -> {ft['prior_alone_ood_after']:.3f} "
                     f"(confirmation seeds {ft['confirm']['prior_alone_ood_before']:.3f} -> "
                     f"{ft['confirm']['prior_alone_ood_after']:.3f})")
    return lines + ([""] if lines else [])
