"""The per-run statistics the report relies on: the reset fraction and the ESS quartiles."""
import numpy as np

from torch_proxpi.app.runner import EpisodeLog


def log(nominal_cost, prior_cost, ess):
    steps, seeds = ess.shape
    zeros = np.zeros(seeds)
    return EpisodeLog(progress=zeros, collided=zeros.astype(bool), collision_step=np.full(seeds, -1),
                      ess_over_k=ess, states=np.zeros((seeds, steps + 1, 2)),
                      signals={"positions": np.zeros((seeds, steps + 1, 2))},
                      scene={"goal": np.zeros((seeds, 2)), "obstacles": np.zeros((seeds, 0, 3))},
                      task_ess_over_k=ess / 2, nominal_cost=nominal_cost, prior_cost=prior_cost)


def test_reset_fraction_is_per_seed_then_averaged_from_the_first_carried_nominal():
    nominal = np.zeros((5, 2))
    # Row 0 compares the prior with the initial zero nominal, not a carried one: it never counts.
    prior = np.array([[9.0, 9.0], [1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, -1.0]])
    assert log(nominal, prior, np.ones((5, 2))).reset_fraction() == 0.5  # seed 0: 3/4 worse, seed 1: 1/4


def test_no_prior_means_no_reset_fraction():
    assert log(np.zeros((3, 2)), None, np.ones((3, 2))).reset_fraction() is None


def test_ess_quartiles_are_over_per_seed_medians():
    ess = np.array([[0.1, 0.5, 0.9], [0.3, 0.5, 0.9], [0.2, 0.5, 0.1]])  # per-seed medians 0.2, 0.5, 0.9
    run = log(np.zeros((3, 3)), None, ess)
    assert np.allclose(run.ess_over_k_quartiles(), [0.35, 0.5, 0.7])
    assert np.allclose(run.ess_over_k_quartiles(common=True), [0.175, 0.25, 0.35])


def test_a_scheme_without_importance_weights_has_no_ess_quartiles():
    assert log(np.zeros((2, 2)), None, np.full((2, 2), np.nan)).ess_over_k_quartiles() is None


def test_arrays_hold_signals_and_scene_and_leave_out_what_is_absent():
    arrays = log(np.zeros((2, 1)), None, np.ones((2, 1))).arrays()
    assert "prior_cost" not in arrays and "outline" not in arrays and arrays["ess_over_k"].shape == (2, 1)
    assert arrays["positions"].shape == (1, 3, 2) and arrays["goal"].shape == (1, 2)
