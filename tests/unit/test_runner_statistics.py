"""The per-run statistics the report relies on: the reset fraction and the ESS quartiles."""
import numpy as np

from torch_proxpi.runner import EpisodeLog


def log(nominal_cost, prior_cost, ess):
    steps, seeds = ess.shape
    zeros = np.zeros(seeds)
    return EpisodeLog(progress=zeros, collided=zeros.astype(bool), ess_over_k=ess, task_ess_over_k=ess / 2,
                      nominal_cost=nominal_cost, prior_cost=prior_cost, positions=np.zeros((seeds, steps + 1, 2)),
                      errors=np.zeros((seeds, steps)), goal=np.zeros((seeds, 2)), obstacles=np.zeros((seeds, 0, 3)))


def test_reset_fraction_is_per_seed_then_averaged():
    nominal = np.zeros((4, 2))
    prior = np.array([[1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, -1.0]])  # seed 0: 3/4 worse, seed 1: 1/4
    assert log(nominal, prior, np.ones((4, 2))).reset_fraction() == 0.5


def test_no_prior_means_no_reset_fraction():
    assert log(np.zeros((3, 2)), None, np.ones((3, 2))).reset_fraction() is None


def test_ess_quartiles_are_over_per_seed_medians():
    ess = np.array([[0.1, 0.5, 0.9], [0.3, 0.5, 0.9], [0.2, 0.5, 0.1]])  # per-seed medians 0.2, 0.5, 0.9
    run = log(np.zeros((3, 3)), None, ess)
    assert np.allclose(run.ess_over_k_quartiles(), [0.35, 0.5, 0.7])
    assert np.allclose(run.ess_over_k_quartiles(common=True), [0.175, 0.25, 0.35])


def test_arrays_leave_out_what_is_absent():
    arrays = log(np.zeros((2, 1)), None, np.ones((2, 1))).arrays()
    assert "prior_cost" not in arrays and arrays["ess_over_k"].shape == (2, 1)
