"""controller.compile: the compiled update and the compiled twin rollout agree with eager to float rounding."""
import time

import pytest
import torch

from torch_proxpi import MPPI, PriorPlan, schemes
from torch_proxpi.app.runner import TaskCost
from torch_proxpi.contract.planning import TwinPlanningModel
from torch_proxpi.tasks.nav2d.task import Nav2DTask
from torch_proxpi.tasks.planar_task import PlanarScene

T, NU, K, B = 8, 3, 32, 4
pytestmark = pytest.mark.integration  # each compiled graph takes seconds to minutes to build on a CPU


def target_cost(target):
    return lambda V: (V - target[:, None, None, :]).square().sum(dim=(-2, -1))


def controller(scheme, compile, dtype=torch.float32):
    return MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5, scheme=scheme,
                action_low=-1.0, action_high=1.0, compile=compile, dtype=dtype)


@pytest.mark.parametrize("scheme", [schemes.ProxPI(alpha=2.0), schemes.GPCCEM()],
                         ids=lambda s: type(s).__name__)
def test_compiled_update_equals_eager(scheme):
    """Three updates in a row (GPC-CEM carries its spread), the same noise drawn: the same nominal.

    In float64, so that "equal to float rounding" is a tight tolerance: in float32 the fused kernels'
    rounding, amplified by the softmax over three updates, reaches ~1e-5 relative."""
    f64 = torch.float64
    target = torch.randn(B, NU, generator=torch.Generator().manual_seed(0), dtype=f64)
    U_p = torch.randn(B, T, NU, generator=torch.Generator().manual_seed(1), dtype=f64).clamp(-1, 1)
    prior = PriorPlan(U_p, lambda V: -(V - U_p[:, None]).square().sum(dim=(-2, -1))) if scheme.needs_log_prob else U_p
    results = {}
    for compile in (False, True):
        scheme.reset()
        ctrl, U = controller(scheme, compile, f64), torch.zeros(B, T, NU, dtype=f64)
        generators = [torch.Generator().manual_seed(10 + b) for b in range(B)]
        start = time.perf_counter()
        for _ in range(3):
            U, info = ctrl.improve(target_cost(target), U, prior=prior, generator=generators)
        print(f"{type(scheme).__name__} compile={compile}: {time.perf_counter() - start:.1f} s for 3 updates")
        results[compile] = U, info
    (eager, eager_info), (compiled, compiled_info) = results[False], results[True]
    print(f"max |compiled - eager|: nominal {(compiled - eager).abs().max():.2e}, "
          f"weights {(compiled_info['weights'] - eager_info['weights']).abs().max():.2e}")
    assert torch.allclose(compiled, eager, rtol=1e-10, atol=1e-12)
    assert torch.allclose(compiled_info["weights"], eager_info["weights"], rtol=1e-9, atol=1e-12)
    assert torch.allclose(compiled_info["ess"], eager_info["ess"], rtol=1e-9)
    assert not torch.equal(eager, torch.zeros_like(eager))  # the updates did move the nominal


def test_compiled_proxpi_passes_gradients_to_the_prior_like_eager():
    target = torch.randn(B, NU, generator=torch.Generator().manual_seed(0))
    gradients = []
    for compile in (False, True):
        U_p = torch.full((B, T, NU), 0.2, requires_grad=True)
        U, _ = controller(schemes.ProxPI(alpha=2.0), compile).improve(
            target_cost(target), torch.zeros(B, T, NU), prior=U_p, generator=torch.Generator().manual_seed(3))
        U.square().sum().backward()
        gradients.append(U_p.grad)
    assert gradients[0].abs().sum() > 0
    assert torch.allclose(gradients[1], gradients[0], rtol=1e-4, atol=1e-7)


def test_compiled_twin_rollout_and_cost_equal_eager():
    """nav2d's torch twin and cost (backend=torch) through one compiled graph: the same sample costs."""
    task = Nav2DTask()
    state = torch.zeros(3, task.state_dim)
    state[:, 0] = torch.tensor([0.0, 0.2, -0.3])
    scene = PlanarScene(goal=torch.tensor([[2.0, 0.5], [1.5, -1.0], [2.5, 0.0]]),
                        obstacles=torch.tensor([[[0.8, 0.3, 0.3]], [[0.7, -0.4, 0.3]], [[1.2, 0.1, 0.3]]]))
    model = TwinPlanningModel(task.dynamics(), task.state_dim, task.action_dim)
    samples = 0.5 * torch.randn(3, K, 20, task.action_dim, generator=torch.Generator().manual_seed(4))
    eager = TaskCost(task, model, scene)(state, samples)
    compiled = TaskCost(task, model, scene, compile=True)(state, samples)
    assert torch.isfinite(eager).all() and eager.std() > 0
    assert torch.allclose(compiled, eager, rtol=1e-5, atol=1e-5)
