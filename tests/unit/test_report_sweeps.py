"""Sweeps over several keys: one curve per combination of the other keys, a column per key, readable ticks."""
import itertools
import os

import pytest

from torch_proxpi.app.results import write_results
from torch_proxpi.report import document as report
from torch_proxpi.report.data import SWEEP_AXES, collect, sweep_rows, sweep_series, varying_settings
from torch_proxpi.report.figures import AXES, draw_sweep, pyplot

from .test_results_report import record

ALPHAS, KS = (0.5, 2.0, 8.0), (16, 64)


def progress_of(alpha, k):
    """A different score per run, so that a curve which mixes runs would be seen."""
    score = 0.3 + alpha / 20 + (0.25 if k == 64 else 0.0)
    return (score, score)


def two_key_sweep(folder):
    for i, (alpha, k) in enumerate(itertools.product(ALPHAS, KS)):
        write_results(folder / str(i), record(alpha=alpha, K=k, progress=progress_of(alpha, k), seed=0,
                                              ess_over_k_median=0.2, ess_over_k_quartiles=[0.1, 0.2, 0.3]))
    return collect([folder])


def test_a_two_key_sweep_gives_one_curve_per_value_of_the_other_key(tmp_path):
    runs = two_key_sweep(tmp_path)
    varying = varying_settings([run.record for run in runs])
    assert varying == ["K", "alpha"]
    rows, superseded = sweep_rows(runs, varying)
    assert superseded == [] and len(rows) == 6
    series = sweep_series(rows, "alpha", varying)
    curves = series[("nav2d", True)]
    assert list(curves) == [("proxpi", (("K", 16),)), ("proxpi", (("K", 64),))]
    for (_, ((_, k),)), points in curves.items():
        assert [p.value for p in points] == list(ALPHAS)
        assert [p.mean for p in points] == pytest.approx([progress_of(a, k)[0] for a in ALPHAS])
    by_k = sweep_series(rows, "K", varying)[("nav2d", True)]
    assert [setting for _, setting in by_k] == [(("alpha", a),) for a in ALPHAS]


def test_the_sweep_figure_labels_each_curve_and_ticks_the_swept_values(tmp_path):
    runs = two_key_sweep(tmp_path)
    rows, _ = sweep_rows(runs, ["K", "alpha"])
    fig = draw_sweep(sweep_series(rows, "alpha", ["K", "alpha"]), "alpha")
    try:
        ax = fig.axes[0]
        lines = {line.get_label(): line.get_ydata().tolist() for line in ax.get_lines()}
        assert lines == {f"ProxPI, K={k}": pytest.approx([progress_of(a, k)[0] for a in ALPHAS]) for k in KS}
        assert ax.get_xscale() == "log"
        assert [label.get_text() for label in ax.get_xticklabels()] == ["0.5", "2", "8"]
        assert ax.get_xticks().tolist() == list(ALPHAS)
        assert ax.xaxis.get_minorticklocs().size == 0  # no crowding 6x10^-1 style minor labels
    finally:
        pyplot().close(fig)


def test_crowded_tick_labels_are_thinned_until_none_overlap(tmp_path):
    alphas = [0.1, 0.12, 0.15, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0]
    for i, alpha in enumerate(alphas):
        write_results(tmp_path / str(i), record(alpha=alpha, ess_over_k_median=0.2))
    rows, _ = sweep_rows(collect([tmp_path]), ["alpha"])
    fig = draw_sweep(sweep_series(rows, "alpha", ["alpha"]), "alpha")
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        shown = [label for label in fig.axes[0].get_xticklabels() if label.get_text()]
        boxes = sorted((label.get_window_extent(renderer) for label in shown), key=lambda box: box.x0)
        assert all(left.x1 < right.x0 for left, right in zip(boxes, boxes[1:]))
        texts = [label.get_text() for label in shown]
        assert texts[0] == "0.1" and "100" in texts and 4 <= len(texts) < len(alphas)
    finally:
        pyplot().close(fig)


def test_a_log_axis_with_zero_still_places_every_value(tmp_path):
    for i, alpha in enumerate((0.0, 0.5, 2.0)):
        write_results(tmp_path / str(i), record(alpha=alpha, ess_over_k_median=0.2))
    rows, _ = sweep_rows(collect([tmp_path]), ["alpha"])
    fig = draw_sweep(sweep_series(rows, "alpha", ["alpha"]), "alpha")
    try:
        assert fig.axes[0].get_xscale() == "symlog"
        assert [label.get_text() for label in fig.axes[0].get_xticklabels()] == ["0", "0.5", "2"]
    finally:
        pyplot().close(fig)


def test_the_sweep_report_has_a_figure_per_key_and_a_column_per_key(tmp_path):
    two_key_sweep(tmp_path)
    assert report.main([str(tmp_path)]) == 0
    for key in ("alpha", "K"):
        assert (tmp_path / f"sweep_{key}.png").exists() and (tmp_path / f"sweep_{key}.pdf").exists()
    summary = (tmp_path / "report.md").read_text()
    assert "| task | split | scheme | K | alpha | progress | successes | collisions |" in summary
    assert "| nav2d | OOD | proxpi | 16 | 0.5 | 0.325 ± 0.010 | 0/2 | 0/2 | 0.200 [0.100, 0.300] |" in summary
    assert "| nav2d | OOD | proxpi | 64 | 8 | 0.950 ± 0.010 | 2/2 |" in summary
    assert "- `sweep_alpha.png` (and .pdf): progress vs alpha, one curve per scheme and K" in summary


@pytest.mark.parametrize("config_sha256", [None, "1" * 64, "2" * 64])
def test_a_rerun_of_one_setting_supersedes_the_older_and_says_so(tmp_path, config_sha256):
    two_key_sweep(tmp_path)
    older = tmp_path / "older"
    write_results(older, record(alpha=2.0, K=16, seed=0, ess_over_k_median=0.2, config_sha256="1" * 64))
    newer = tmp_path / "rerun"
    write_results(newer, record(alpha=2.0, K=16, progress=(0.0, 0.0), seed=0, ess_over_k_median=0.2,
                                config_sha256=config_sha256))
    os.utime(older / "results.json", (1.9e9, 1.9e9))
    os.utime(newer / "results.json", (2e9, 2e9))  # unmistakably the newest file
    runs = collect([tmp_path])
    rows, superseded = sweep_rows(runs, ["K", "alpha"])
    assert len(superseded) == 2 and len(rows) == 6 and all(new.folder == newer for _, new in superseded)
    assert [r.record["progress_mean"] for r in rows if (r.record["K"], r.record["alpha"]) == (16, 2.0)] == [0.0]
    assert report.main([str(tmp_path)]) == 0
    summary = (tmp_path / "report.md").read_text()
    assert "2 older run(s) left out" in summary
    # Only a rerun whose recorded config differs from the older one's is a hidden, different configuration.
    assert ("1 of them had another configuration" in summary) == (config_sha256 == "2" * 64)


def test_settings_beside_the_axis_tell_curves_apart(tmp_path):
    # Two seed ranges of one alpha sweep (tuning and held-out seeds) are two curves, not one zigzag.
    for i, (alpha, seed) in enumerate(itertools.product(ALPHAS, (0, 1000))):
        write_results(tmp_path / str(i), record(alpha=alpha, seed=seed, ess_over_k_median=0.2))
    runs = collect([tmp_path])
    varying = varying_settings([run.record for run in runs])
    assert varying == ["alpha", "seed"]
    rows, _ = sweep_rows(runs, varying)
    assert list(sweep_series(rows, "alpha", varying)[("nav2d", True)]) == [("proxpi", (("seed", 0),)),
                                                                          ("proxpi", (("seed", 1000),))]


def test_every_sweep_axis_has_an_axis_label():
    assert set(AXES) == set(SWEEP_AXES)


def test_a_rho_sweep_adds_an_ess_row_with_plain_labels_and_the_floor(tmp_path):
    for i, (rho, ess) in enumerate(((0.0, 0.2), (0.5, 0.05), (1.0, 0.02))):
        write_results(tmp_path / str(i), record(rho=rho, ess_over_k_median=ess,
                                                ess_over_k_quartiles=[ess / 2, ess, ess * 1.5]))
    rows, _ = sweep_rows(collect([tmp_path]), ["rho"])
    fig = draw_sweep(sweep_series(rows, "rho", ["rho"]), "rho")
    try:
        fig.canvas.draw()
        ess_axis = fig.axes[1]
        assert ess_axis.get_yscale() == "log"
        assert [line.get_ydata()[0] for line in ess_axis.get_lines() if line.get_label().startswith("1/K")] == [1 / 64]
        labels = [label.get_text() for label in ess_axis.get_yticklabels() if label.get_text()]
        assert {"0.01", "0.02", "0.05", "0.1", "0.2"} <= set(labels)
        assert not any("10^" in text or "e-" in text for text in labels)
    finally:
        pyplot().close(fig)
