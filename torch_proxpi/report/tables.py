"""The report's tables as text: the paper's progress tables (Markdown, LaTeX) and the sweep table."""
from __future__ import annotations

from torch_proxpi.report.data import Cells, Run, group_of, success_count
from torch_proxpi.report.names import scheme_label, scheme_rank, split_label, task_label, value_text
from torch_proxpi.tasks.metrics import SUCCESS_PROGRESS

BOLD_WITHIN = 0.01  # the paper's rule: bold the best and every scheme within 0.01 of it
MISSING = "n/a"  # a (task, scheme) pair without results, as in the paper's tables
MISSING_NOTE = (f"{MISSING}: no results for this task and scheme (Residual-MPPI needs a prior with a likelihood "
                f"and a task with a residual cost).")
SUCCESS_NOTE = (f"(s/n): seeds with progress ≥ {SUCCESS_PROGRESS:g} out of the seeds run; "
                f"c collisions: seeds that touched an obstacle.")


def bold_set(means: dict[str, float]) -> set[str]:
    best = max(means.values())
    return {scheme for scheme, mean in means.items() if mean >= best - BOLD_WITHIN}


def progress_tables(cells: Cells, successes: bool = False) -> tuple[str, str]:
    """Markdown and LaTeX: one table per split, rows = tasks, columns = schemes, mean ± std.

    successes: also give each Markdown cell its success count, as report.md does.
    """
    markdown, latex = [], []
    for ood in (False, True):
        rows = sorted(task for task, split in cells if split == ood)
        if not rows:
            continue
        columns = sorted({s for task in rows for s in cells[(task, ood)]}, key=lambda s: (scheme_rank(s), s))
        title = "Out-of-distribution" if ood else "In-distribution"
        labels = [scheme_label(s) for s in columns]
        markdown += [f"### {title} task progress (mean ± std)", "", "| Task | " + " | ".join(labels) + " |",
                     "|---" * (len(columns) + 1) + "|"]
        latex += [f"% {title} task progress (mean +- std); bold: best and within {BOLD_WITHIN}",
                  r"\begin{tabular}{l" + "c" * len(columns) + "}", r"\toprule",
                  "Task & " + " & ".join(labels) + r" \\", r"\midrule"]
        any_missing = False
        for task in rows:
            cell = {scheme: run.record for scheme, run in cells[(task, ood)].items()}
            bold = bold_set({s: r["progress_mean"] for s, r in cell.items()})
            md_cells, tex_cells = [], []
            for s in columns:
                if s not in cell:
                    any_missing = True
                    md_cells.append(MISSING)
                    tex_cells.append(MISSING)
                    continue
                mean, std = cell[s]["progress_mean"], cell[s]["progress_std"]
                md, tex = f"{mean:.3f} ± {std:.3f}", f"{mean:.3f}{{\\pm}}{std:.3f}"
                md = f"**{md}**" if s in bold else md
                md_cells.append(f"{md} ({success_count(cell[s])}/{cell[s]['seeds']}{_collisions(cell[s])})"
                                if successes else md)
                tex_cells.append(f"$\\mathbf{{{tex}}}$" if s in bold else f"${tex}$")
            markdown.append(f"| {task_label(task)} | " + " | ".join(md_cells) + " |")
            latex.append(f"{task_label(task)} & " + " & ".join(tex_cells) + r" \\")
        markdown.append("")
        latex += [r"\bottomrule", r"\end{tabular}"]
        notes = ([f"Bold: the best scheme of a row and every scheme within {BOLD_WITHIN:g} of it."]
                 + ([SUCCESS_NOTE] if successes else []) + ([MISSING_NOTE] if any_missing else []))
        markdown += [" ".join(notes), ""]
        latex += ([f"% {MISSING_NOTE}"] if any_missing else []) + [""]
    return "\n".join(markdown), "\n".join(latex)


def _collisions(record: dict) -> str:
    return f", {record['collisions']} collisions" if record.get("collisions") else ""


def _ess_text(record: dict) -> str:
    quartiles = record.get("ess_over_k_quartiles")
    if record["ess_over_k_median"] is None or not quartiles or None in quartiles:
        return MISSING
    q25, median, q75 = quartiles
    return f"{median:.3f} [{q25:.3f}, {q75:.3f}]"


def sweep_table(rows: list[Run], varying: list[str]) -> str:
    """The numbers behind the sweep figures: one row per run, a column per varying setting, Markdown."""
    header = ["task", "split", "scheme", *varying, "progress", "successes", "collisions", "ESS/K median [IQR]",
              "reset fraction"]
    lines = ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for run in rows:
        r = run.record
        task, ood, scheme = group_of(r)
        reset = MISSING if r["reset_fraction"] is None else f"{r['reset_fraction']:.2f}"
        cells = [task, split_label(ood), scheme, *(value_text(r.get(key)) for key in varying),
                 f"{r['progress_mean']:.3f} ± {r['progress_std']:.3f}", f"{success_count(r)}/{r['seeds']}",
                 f"{r['collisions']}/{r['seeds']}", _ess_text(r), reset]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines + ["", SUCCESS_NOTE])
