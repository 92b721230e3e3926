"""``python -m torch_proxpi.report DIR [DIR ...]``: the paper's tables and figures from results files.

Reads every valid ``results.json`` under the given folders (never a partial one: they are
written atomically and checked on read) and writes, into ``--out`` (default: the first DIR),
report.md listing every figure with the numbers behind it, and:
- for runs at fixed settings: tables.md, tables.tex, trajectories_<task>_<split>.png, and the
  common-cost ESS bars (Fig. 8) when there are OOD runs;
- for sweeps (runs that differ in rho, K, sigma_scale or alpha): sweep_<key>.png/.pdf.
"""
from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from torch_proxpi.figures import ess_bars, pyplot, save_figure, sweep_figure, swept_parameters
from torch_proxpi.results import DIAGNOSTICS_NAME, RESULTS_NAME, read_results

SCHEME_ORDER = ["vanilla", "warmstart", "mixture", "mixture_elite", "blend", "gpc_cem", "residual_mppi", "proxpi"]
SCHEME_LABEL = {"vanilla": "Vanilla MPPI", "warmstart": "Warm-start", "mixture": "Mixture",
                "mixture_elite": "Mixture-Elite", "blend": "Blend", "gpc_cem": "GPC-CEM",
                "residual_mppi": "Residual-MPPI", "proxpi": "ProxPI"}
TASK_LABEL = {"nav2d": "2D navigation", "reach2d": "2D reaching", "fr3_obstacle": "FR3 obstacle",
              "go2_rear": "Go2 rear-up", "g1_squat": "G1 squat"}
BOLD_WITHIN = 0.01  # the paper's rule: bold the best and every scheme within 0.01 of it


def collect(directories: list[Path]) -> list[tuple[Path, dict]]:
    """(run folder, record) of every valid results file under ``directories``."""
    runs = []
    for directory in directories:
        for path in sorted(Path(directory).rglob(RESULTS_NAME)):
            record = read_results(path)
            if record is None:
                print(f"warning: skipping {path}: not a complete results file", file=sys.stderr)
            else:
                runs.append((path.parent, record))
    return runs


def by_cell(runs: list[tuple[Path, dict]]) -> dict[tuple[str, bool], dict[str, tuple[Path, dict]]]:
    """{(task, ood): {scheme: (folder, record)}}; of repeated cells the newest file wins."""
    cells: dict = defaultdict(dict)
    for folder, record in sorted(runs, key=lambda run: (run[0] / RESULTS_NAME).stat().st_mtime):
        cells[(record["task"], record["ood"])][record["scheme"]] = (folder, record)
    return cells


def bold_set(means: dict[str, float]) -> set[str]:
    best = max(means.values())
    return {scheme for scheme, mean in means.items() if mean >= best - BOLD_WITHIN}


def tables(cells) -> tuple[str, str]:
    """Markdown and LaTeX: one table per split, rows = tasks, columns = schemes, mean +- std."""
    markdown, latex = [], []
    for ood in (False, True):
        rows = sorted(task for task, split in cells if split == ood)
        if not rows:
            continue
        schemes = [s for s in SCHEME_ORDER if any(s in cells[(task, ood)] for task in rows)]
        title = "Out-of-distribution" if ood else "In-distribution"
        markdown += [f"### {title} task progress (mean ± std)", "",
                     "| Task | " + " | ".join(SCHEME_LABEL[s] for s in schemes) + " |",
                     "|---" * (len(schemes) + 1) + "|"]
        latex += [f"% {title} task progress (mean +- std); bold: best and within {BOLD_WITHIN}",
                  r"\begin{tabular}{l" + "c" * len(schemes) + "}", r"\toprule",
                  "Task & " + " & ".join(SCHEME_LABEL[s] for s in schemes) + r" \\", r"\midrule"]
        for task in rows:
            cell = cells[(task, ood)]
            means = {s: cell[s][1]["progress_mean"] for s in schemes if s in cell}
            bold = bold_set(means)
            md_cells, tex_cells = [], []
            for s in schemes:
                if s not in cell:
                    md_cells.append("—")
                    tex_cells.append("---")
                    continue
                mean, std = cell[s][1]["progress_mean"], cell[s][1]["progress_std"]
                md, tex = f"{mean:.3f} ± {std:.3f}", f"{mean:.3f}{{\\pm}}{std:.3f}"
                md_cells.append(f"**{md}**" if s in bold else md)
                tex_cells.append(f"$\\mathbf{{{tex}}}$" if s in bold else f"${tex}$")
            label = TASK_LABEL.get(task, task)
            markdown.append(f"| {label} | " + " | ".join(md_cells) + " |")
            latex.append(f"{label} & " + " & ".join(tex_cells) + r" \\")
        markdown.append("")
        latex += [r"\bottomrule", r"\end{tabular}", ""]
    return "\n".join(markdown), "\n".join(latex)


def trajectory_figure(task: str, ood: bool, cell: dict[str, tuple[Path, dict]], out: Path, seed_index: int = 0):
    """Executed path of one seed per scheme, with its obstacles and goal (Fig. 2, first two columns)."""
    plt = pyplot()
    schemes = [s for s in SCHEME_ORDER if s in cell and (cell[s][0] / DIAGNOSTICS_NAME).exists()]
    if not schemes:
        return None
    columns = min(4, len(schemes))
    rows = -(-len(schemes) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(2.8 * columns, 2.9 * rows), squeeze=False)
    for ax in axes.flat[len(schemes):]:
        ax.set_visible(False)
    for ax, scheme in zip(axes.flat, schemes):
        folder, record = cell[scheme]
        with np.load(folder / DIAGNOSTICS_NAME) as diagnostics:
            path = diagnostics["positions"][seed_index]
            goal = diagnostics["goal"][seed_index]
            obstacles = diagnostics["obstacles"][seed_index]
        for x, y, r in obstacles:
            ax.add_patch(plt.Circle((x, y), r, color="0.45", alpha=0.8))
        ax.plot(path[:, 0], path[:, 1], color="tab:orange", lw=2)
        ax.plot(*path[0], "o", color="k", ms=4, label="start")
        ax.plot(*goal, "*", color="tab:green", ms=10, label="goal")
        score = record["progress"][seed_index]
        ok = score > 0.5
        ax.set_title(f"{SCHEME_LABEL[scheme]} {'✓' if ok else '✗'}\np = {score:.3f}", fontsize=9,
                     color="k" if ok else "tab:red")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]", fontsize=8)
        ax.set_ylabel("y [m]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7, loc="best")
    fig.suptitle(f"{TASK_LABEL.get(task, task)}, {'OOD' if ood else 'ID'}: executed trajectories (seed {seed_index})",
                 fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out / f"trajectories_{task}_{'ood' if ood else 'id'}.png")


def sweep_table(key: str, data: dict) -> str:
    """The numbers behind a sweep figure: progress, successes and ESS/K per value, Markdown."""
    lines = [f"| task | scheme | {key} | progress | successes | ESS/K median [IQR] | reset fraction |", "|---" * 7 + "|"]
    for task, by_scheme in data.items():
        for scheme, points in by_scheme.items():
            for value, mean, std, successes, seeds, q25, med, q75, reset in points:
                reset_text = "—" if reset is None else f"{reset:.2f}"
                lines.append(f"| {task} | {scheme} | {value:g} | {mean:.3f} ± {std:.3f} | {successes}/{seeds} | "
                             f"{med:.3f} [{q25:.3f}, {q75:.3f}] | {reset_text} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m torch_proxpi.report", description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", type=Path, help="folders holding results.json files (searched recursively)")
    parser.add_argument("--out", type=Path, default=None, help="where to write the report (default: first DIR)")
    args = parser.parse_args(argv)
    missing = [str(d) for d in args.dirs if not d.is_dir()]
    if missing:
        print(f"error: not a folder: {', '.join(missing)}", file=sys.stderr)
        return 2
    runs = collect(args.dirs)
    if not runs:
        print(f"error: no valid {RESULTS_NAME} under {', '.join(map(str, args.dirs))}", file=sys.stderr)
        return 2
    out = args.out or args.dirs[0]
    out.mkdir(parents=True, exist_ok=True)
    records = [record for _, record in runs]
    swept = swept_parameters(records)
    summary = ["# torch-proxpi report", "", f"{len(runs)} runs from {', '.join(map(str, args.dirs))}", ""]
    if swept:
        for key in swept:
            path, data = sweep_figure(records, key, out, SCHEME_LABEL)
            summary += [f"## `{path.name}` (and .pdf): progress vs {key}", "", sweep_table(key, data), ""]
    else:
        cells = by_cell(runs)
        markdown, latex = tables(cells)
        (out / "tables.md").write_text(markdown)
        (out / "tables.tex").write_text(latex)
        summary += [markdown, "## Figures", ""]
        for (task, ood), cell in sorted(cells.items()):
            figure = trajectory_figure(task, ood, cell, out)
            if figure is not None:
                summary.append(f"- `{figure.name}` (and .pdf): executed trajectories per scheme, seed 0")
        if any(r["ood"] for r in records):
            path, numbers = ess_bars(records, out, SCHEME_LABEL, SCHEME_ORDER)
            summary.append(f"- `{path.name}` (and .pdf): ESS/K [q25, median, q75] under the task cost at a "
                           f"common temperature: " + "; ".join(
                               f"{task}: " + ", ".join(f"{s} {q[1]:.3f} [{q[0]:.3f}, {q[2]:.3f}]" for s, q in n.items())
                               for task, n in numbers.items()))
    text = "\n".join(summary) + "\n"
    (out / "report.md").write_text(text)
    print(text)
    print(f"report written to {out / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
