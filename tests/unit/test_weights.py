import math

import torch

from torch_proxpi.weights import effective_sample_size, softmax_weights, weighted_mean


def test_min_shifted_weights_are_a_stable_softmax():
    costs = torch.tensor([[1000.0, 1001.0, 1002.0]])
    w, invalid = softmax_weights(costs, temperature=1.0)
    expected = torch.tensor([1.0, math.exp(-1), math.exp(-2)])
    assert torch.allclose(w[0], expected / expected.sum())
    assert not invalid.any()


def test_ess_spans_one_to_k():
    assert effective_sample_size(torch.full((1, 8), 1 / 8)).item() == 8.0
    assert effective_sample_size(torch.tensor([[1.0, 0, 0, 0]])).item() == 1.0


def test_nan_and_inf_costs_get_zero_weight_and_never_poison_the_mean():
    costs = torch.tensor([[0.0, float("nan"), float("inf"), 1.0]])
    w, invalid = softmax_weights(costs, temperature=1.0)
    assert w[0, 1] == 0 and w[0, 2] == 0 and not invalid.any()
    samples = torch.ones(1, 4, 2, 1)
    samples[0, 1] = float("nan")
    assert torch.isfinite(weighted_mean(w, samples)).all()


def test_all_invalid_is_flagged_per_problem():
    costs = torch.tensor([[float("nan"), float("inf")], [0.0, 1.0]])
    w, invalid = softmax_weights(costs, temperature=0.1)
    assert invalid.tolist() == [True, False]
    assert torch.isfinite(w).all()


def test_all_invalid_row_has_finite_zero_gradients():
    costs = torch.tensor([[float("nan"), float("inf")], [0.0, 1.0]], requires_grad=True)
    w, _ = softmax_weights(costs, temperature=0.1)
    (w * torch.tensor([[1.0, 2.0], [3.0, 4.0]])).sum().backward()
    assert torch.isfinite(costs.grad).all()
    assert (costs.grad[0] == 0).all() and costs.grad[1].abs().sum() > 0
