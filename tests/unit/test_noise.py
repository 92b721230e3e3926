"""Sampling noise kinds: spline shape, smoothness and statistics; per-problem generators."""
import numpy as np
import pytest
import torch

from torch_proxpi import MPPI
from torch_proxpi.noise import GaussianNoise, SplineNoise, knot_brackets, make_noise

DT = torch.float64


def draw(noise, batch=2, samples=3, horizon=13, action_dim=2, generator=None):
    return noise.sample(batch, samples, horizon, action_dim, generator, DT, torch.device("cpu"))


def test_spline_noise_is_a_linear_interpolation_of_its_knots():
    # T = 13 and 4 knots put the knots exactly on steps 0, 4, 8 and 12.
    V = draw(SplineNoise(knots=4, horizon=13), generator=torch.Generator().manual_seed(0))
    assert V.shape == (2, 3, 13, 2)
    knots = V[:, :, [0, 4, 8, 12]].numpy()
    between = np.stack([np.interp(np.arange(13), [0, 4, 8, 12], knots[b, k, :, i])
                        for b in range(2) for k in range(3) for i in range(2)])
    assert np.allclose(V.permute(0, 1, 3, 2).reshape(-1, 13).numpy(), between)


def test_spline_noise_is_smooth_where_gaussian_noise_is_not():
    g = torch.Generator().manual_seed(1)
    spline = draw(SplineNoise(knots=4, horizon=13), samples=500, generator=g)
    gaussian = draw(GaussianNoise(), samples=500, generator=g)
    # Second differences vanish inside a segment and appear only at the two interior knots.
    curvature = spline.diff(n=2, dim=2).abs().amax(dim=(0, 1, 3))
    interior_knots = {3, 7}  # second difference centred on steps 4 and 8
    assert all(curvature[i] < 1e-12 for i in range(11) if i not in interior_knots)
    assert spline.diff(dim=2).square().mean() < 0.1 * gaussian.diff(dim=2).square().mean()


def test_spline_knots_are_standard_normal_and_steps_between_have_the_interpolated_std():
    V = draw(SplineNoise(knots=4, horizon=13), batch=1, samples=40000, action_dim=1,
             generator=torch.Generator().manual_seed(2))
    std = V[0, :, :, 0].std(dim=0)
    w = torch.tensor([0, 0.25, 0.5, 0.75] * 3 + [0], dtype=DT)
    assert torch.allclose(std, ((1 - w).square() + w.square()).sqrt(), atol=0.015)
    assert abs(V.mean()) < 0.01
    # Neighbouring steps inside a segment are strongly correlated: one knot pair drives both.
    corr = torch.corrcoef(V[0, :, :2, 0].T)[0, 1]
    assert corr > 0.9


@pytest.mark.parametrize("horizon, knots", [(20, 4), (7, 7), (5, 1), (1, 1), (40, 6)])
def test_every_step_is_a_convex_blend_of_its_neighbouring_knots_from_first_to_last(horizon, knots):
    left, w = knot_brackets(horizon, knots, DT, torch.device("cpu"))
    assert (w >= 0).all() and (w <= 1).all() and (left >= 0).all() and (left <= max(knots - 2, 0)).all()
    assert left[0] == 0 and w[0] == 0  # step 0 is the first knot
    assert knots == 1 or (left[-1] == knots - 2 and w[-1] == 1)  # step T - 1 is the last knot
    if knots > 1:  # knot coordinate of each step, evenly increasing
        assert torch.allclose((left + w).diff(), torch.full((horizon - 1,), (knots - 1) / (horizon - 1), dtype=DT))


def test_spline_noise_of_one_problem_does_not_depend_on_its_batch():
    noise = SplineNoise(knots=3, horizon=10)
    together = draw(noise, batch=3, horizon=10, generator=[torch.Generator().manual_seed(s) for s in (5, 6, 7)])
    alone = draw(noise, batch=1, horizon=10, generator=[torch.Generator().manual_seed(6)])
    assert torch.equal(together[1], alone[0])


def test_mppi_with_spline_noise_samples_splines_scaled_by_sigma():
    ctrl = MPPI(horizon=13, action_dim=2, num_samples=8, sigma=[0.1, 0.4], temperature=0.1, noise="spline",
                noise_knots=4, dtype=DT)
    _, info = ctrl.improve(lambda V: V.square().sum(dim=(-2, -1)), torch.zeros(1, 13, 2, dtype=DT),
                           generator=torch.Generator().manual_seed(8))
    V = info["samples"]
    assert V.diff(n=2, dim=2)[:, :, [0, 1, 2, 4, 5, 6, 8, 9, 10]].abs().max() < 1e-12
    # The same knots scaled per dimension: sigma multiplies the spline.
    reference = draw(SplineNoise(4, 13), batch=1, samples=8, generator=torch.Generator().manual_seed(8))
    assert torch.allclose(V, reference * torch.tensor([0.1, 0.4], dtype=DT))


@pytest.mark.parametrize("kind, knots, fragment", [
    ("spline", 0, "noise_knots"), ("spline", 21, "noise_knots"), ("spline", 2.5, "noise_knots"),
    ("gaussian", 4, "applies only to noise='spline'"), ("pink", None, "noise must be one of"),
])
def test_bad_noise_settings_are_rejected(kind, knots, fragment):
    with pytest.raises(ValueError, match=fragment):
        make_noise(kind, horizon=20, knots=knots)


def test_spline_default_knots_fit_a_short_horizon():
    assert make_noise("spline", horizon=20).knots == 4 and make_noise("spline", horizon=3).knots == 3
