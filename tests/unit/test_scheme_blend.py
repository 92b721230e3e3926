"""Blend: every sample around l * U + (1 - l) * U_p, task cost only."""
import pytest
import torch

from torch_proxpi import MPPI, PriorPlan, schemes

B, T, NU, K = 2, 4, 2, 8
DT = torch.float64


@pytest.mark.parametrize("blend", [0.5, 0.25, 1.0, 0.0])
def test_every_sample_is_centred_on_the_blend_of_nominal_and_prior(blend):
    g = torch.Generator().manual_seed(0)
    U, U_p = torch.randn(B, T, NU, generator=g, dtype=DT), torch.randn(B, T, NU, generator=g, dtype=DT)
    noise = torch.randn(B, K, T, NU, generator=g, dtype=DT)
    sigma = torch.tensor([0.1, 0.3], dtype=DT)
    V = schemes.Blend(blend).propose(U, PriorPlan(U_p), noise, sigma)
    centre = blend * U + (1 - blend) * U_p
    assert torch.allclose(V, centre[:, None] + noise * sigma)


def test_blend_update_is_the_softmax_mean_of_its_blended_samples():
    g = torch.Generator().manual_seed(1)
    U, U_p = torch.zeros(B, T, NU, dtype=DT), torch.full((B, T, NU), 2.0, dtype=DT)
    lam = 0.3
    ctrl = MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=1e-3, temperature=lam, scheme=schemes.Blend(0.25),
                dtype=DT)
    U_next, info = ctrl.improve(lambda V: V.sum(dim=(-2, -1)), U, prior=U_p, generator=g)
    assert torch.allclose(info["samples"], torch.full_like(info["samples"], 1.5), atol=1e-2)  # 0.25 * 0 + 0.75 * 2
    assert torch.allclose(info["weights"], torch.softmax(-info["costs"] / lam, dim=1))
    assert torch.allclose(U_next, torch.einsum("bk,bkti->bti", info["weights"], info["samples"]))


def test_blend_outside_the_unit_interval_is_rejected():
    with pytest.raises(ValueError, match="blend"):
        schemes.Blend(1.5)
