"""Fixed-setting reports: n/a cells, success counts at SUCCESS_PROGRESS, and Fig. 8 with what it leaves out."""
from torch_proxpi.app.results import write_results
from torch_proxpi.report import document as report
from torch_proxpi.report.data import by_cell, collect, ess_selection, success_count
from torch_proxpi.report.tables import progress_tables
from torch_proxpi.tasks.metrics import SUCCESS_PROGRESS

from .test_results_report import record

FIG8_ESS = dict(ess_over_k_median=0.2, ess_over_k_quartiles=[0.1, 0.2, 0.3], task_ess_over_k_quartiles=[0.05, 0.1, 0.2])


def test_success_is_progress_at_or_above_the_one_threshold():
    assert SUCCESS_PROGRESS == 0.9
    assert success_count(record(progress=(0.9, 0.8999, 1.0, 0.6, 0.0))) == 2


def test_a_scheme_without_results_on_a_task_is_na_in_both_tables(tmp_path):
    # Residual-MPPI ran on reach2d only (say nav2d's prior had no likelihood): nav2d's cell is n/a.
    write_results(tmp_path / "a", record(task="nav2d", scheme="vanilla"))
    write_results(tmp_path / "b", record(task="reach2d", scheme="vanilla"))
    write_results(tmp_path / "c", record(task="reach2d", scheme="residual_mppi", progress=(0.5, 0.5)))
    cells, _ = by_cell(collect([tmp_path]))
    markdown, latex = progress_tables(cells)
    assert "| 2D navigation | **0.990 ± 0.010** | n/a |" in markdown
    assert "| 2D reaching | **0.990 ± 0.010** | 0.500 ± 0.010 |" in markdown
    assert r"2D navigation & $\mathbf{0.990{\pm}0.010}$ & n/a \\" in latex
    assert "n/a: no results for this task and scheme" in markdown and "% n/a: no results" in latex


def test_report_md_gives_each_cell_its_success_count(tmp_path):
    write_results(tmp_path / "v", record(scheme="vanilla", progress=(0.95, 0.9, 0.6), **FIG8_ESS))
    write_results(tmp_path / "w", record(scheme="warmstart", progress=(0.0, 0.0, 0.0), **FIG8_ESS))
    assert report.main([str(tmp_path)]) == 0
    summary = (tmp_path / "report.md").read_text()
    assert "| 2D navigation | **0.817 ± 0.010** (2/3) | 0.000 ± 0.010 (0/3) |" in summary
    assert "(s/n): seeds with progress ≥ 0.9" in summary
    assert "(2/3)" not in (tmp_path / "tables.md").read_text()  # the paper's table stays as the paper has it


def test_only_a_gpc_cem_ood_run_gives_a_report_without_fig8(tmp_path):
    write_results(tmp_path / "g", record(scheme="gpc_cem", ess_over_k_median=None,
                                         task_ess_over_k_quartiles=[0.05, 0.1, 0.2]))
    assert report.main([str(tmp_path)]) == 0
    summary = (tmp_path / "report.md").read_text()
    assert not (tmp_path / "ess_common_cost.png").exists()
    assert "Fig. 8 (common-cost ESS) not drawn: no OOD run records a comparable ESS" in summary
    assert "left out of Fig. 8" in summary and "GPC-CEM (2D navigation)" in summary


def test_fig8_leaves_out_schemes_whose_ess_is_na_and_old_files_without_it(tmp_path):
    write_results(tmp_path / "p", record(scheme="proxpi", **FIG8_ESS))
    write_results(tmp_path / "g", record(scheme="gpc_cem", **{**FIG8_ESS, "ess_over_k_median": None}))
    write_results(tmp_path / "m", record(scheme="mixture", ess_over_k_median=0.3))  # no common-cost ESS recorded
    write_results(tmp_path / "i", record(scheme="vanilla", ood=False, **FIG8_ESS))  # ID: not in Fig. 8
    cells, _ = by_cell(collect([tmp_path]))
    bars, left_out = ess_selection(cells)
    assert bars == {"nav2d": {"proxpi": ((0.05, 0.1, 0.2), 64)}}
    assert left_out == [("nav2d", "mixture"), ("nav2d", "gpc_cem")]
    assert report.main([str(tmp_path)]) == 0
    assert (tmp_path / "ess_common_cost.png").exists()
    assert "Mixture (2D navigation), GPC-CEM (2D navigation)" in (tmp_path / "report.md").read_text()
