"""A prior queried beside the sample rollout (MPPI.improve with a PriorQuery) gives the sequential update."""
import threading

import pytest
import torch
from torch import nn

from torch_proxpi import MPPI, PriorPlan, schemes
from torch_proxpi.beside import run_beside
from torch_proxpi.prior_plan import PriorQuery

T, NU, K, B = 5, 2, 16, 3


class LinearPrior(nn.Module):
    """U_p = the state mapped through one trainable layer; records the thread of each call."""

    horizon, action_dim, source_files = T, NU, ()

    def __init__(self, wait_for=None):
        super().__init__()
        self.layer = nn.Linear(NU, T * NU).double()
        self.wait_for = wait_for
        self.threads = []

    def reset(self, batch_size, seeds):
        pass

    def forward(self, state, scene):
        self.threads.append(threading.get_ident())
        if self.wait_for is not None:
            self.wait_for.wait()
        return self.layer(state).view(-1, T, NU)


def rollout_cost(wait_for=None, threads=None):
    def cost(state, V):
        if threads is not None:
            threads.append(threading.get_ident())
        if wait_for is not None:
            wait_for.wait()
        path = state[:, None, None, :] + 0.1 * V.cumsum(dim=2)
        return path.square().sum(dim=(-2, -1))
    return cost


def controller(scheme, cost):
    return MPPI(horizon=T, action_dim=NU, num_samples=K, sigma=0.3, temperature=0.5, scheme=scheme,
                rollout_cost=cost, dtype=torch.float64)


def closed_loop(ctrl, prior, state, beside, steps=4):
    ctrl.reset(B, seeds=range(B))
    actions, infos = [], []
    for _ in range(steps):
        plan = PriorQuery(prior, state, None) if beside else prior(state, None)
        action, info = ctrl(state, prior=plan)
        actions.append(action)
        infos.append(info)
        state = state + 0.1 * action
    return torch.stack(actions), infos


@pytest.mark.parametrize("scheme", [schemes.ProxPI(alpha=2.0), schemes.AdaptiveProxPI(alpha=2.0, tolerance=0.5),
                                    schemes.Vanilla()], ids=lambda s: type(s).__name__)
def test_an_update_beside_the_rollout_equals_the_sequential_one_exactly(scheme):
    prior, state = LinearPrior(), torch.randn(B, NU, dtype=torch.float64)
    ctrl = controller(scheme, rollout_cost())
    sequential, infos = closed_loop(ctrl, prior, state, beside=False)
    overlapped, overlapped_infos = closed_loop(ctrl, prior, state, beside=True)
    assert torch.equal(sequential, overlapped)
    for a, b in zip(infos, overlapped_infos):
        assert torch.equal(a["weights"], b["weights"]) and torch.equal(a["nominal"], b["nominal"])
        assert torch.equal(a["prior"].actions, b["prior"].actions)


def test_proxpi_queries_the_prior_while_the_rollout_runs():
    # Both sides wait at one barrier: it opens only if the query and the rollout are in flight at once.
    both = threading.Barrier(2, timeout=10)
    cost_threads = []
    prior = LinearPrior(wait_for=both)
    ctrl = controller(schemes.ProxPI(alpha=1.0), rollout_cost(wait_for=both, threads=cost_threads))
    ctrl.reset(B, seeds=range(B))
    ctrl(torch.randn(B, NU, dtype=torch.float64), prior=PriorQuery(prior, torch.randn(B, NU, dtype=torch.float64), None))
    assert cost_threads == [threading.get_ident()] and prior.threads[0] != threading.get_ident()


@pytest.mark.parametrize("scheme", [schemes.WarmStart(), schemes.Blend(), schemes.Mixture(), schemes.GPCCEM()],
                         ids=lambda s: type(s).__name__)
def test_a_scheme_that_samples_around_the_prior_queries_it_first(scheme):
    order = []

    class RecordedPrior(LinearPrior):
        def forward(self, state, scene):
            order.append("prior")
            return super().forward(state, scene)

    prior, state = RecordedPrior(), torch.randn(B, NU, dtype=torch.float64)
    plain = rollout_cost()
    ctrl = controller(scheme, lambda s, V: order.append("cost") or plain(s, V))
    ctrl.reset(B, seeds=range(B))
    queried, _ = ctrl(state, prior=PriorQuery(prior, state, None))
    assert order == ["prior", "cost"] and prior.threads == [threading.get_ident()]
    scheme.reset()
    ctrl.reset(B, seeds=range(B))
    planned, _ = ctrl(state, prior=prior(state, None))
    assert torch.equal(queried, planned)


def test_gradients_reach_the_prior_through_a_query_beside_the_rollout():
    prior, state = LinearPrior(), torch.randn(B, NU, dtype=torch.float64)
    ctrl = controller(schemes.ProxPI(alpha=2.0), rollout_cost())
    nominal = torch.zeros(B, T, NU, dtype=torch.float64)
    grads = []
    for plan in (lambda: prior(state, None), lambda: PriorQuery(prior, state, None)):
        prior.zero_grad()
        improved, _ = ctrl.improve(lambda V: rollout_cost()(state, V), nominal, plan(),
                                   [torch.Generator().manual_seed(b) for b in range(B)])
        improved.square().sum().backward()
        grads.append(prior.layer.weight.grad.clone())
    assert grads[0].abs().sum() > 0 and torch.equal(*grads)


def test_the_query_runs_under_the_callers_no_grad():
    prior, state = LinearPrior(), torch.randn(B, NU, dtype=torch.float64)
    ctrl = controller(schemes.ProxPI(alpha=2.0), rollout_cost())
    ctrl.reset(B, seeds=range(B))
    with torch.no_grad():
        _, info = ctrl(state, prior=PriorQuery(prior, state, None))
    assert not info["prior"].actions.requires_grad and not info["nominal"].requires_grad


def test_a_failing_query_is_raised_in_the_caller_after_the_rollout_finished():
    class BrokenPrior(LinearPrior):
        def forward(self, state, scene):
            raise RuntimeError("prior broke")

    finished = []
    plain = rollout_cost()
    ctrl = controller(schemes.ProxPI(alpha=2.0), lambda s, V: (finished.append(True), plain(s, V))[1])
    ctrl.reset(B, seeds=range(B))
    state = torch.randn(B, NU, dtype=torch.float64)
    with pytest.raises(RuntimeError, match="prior broke"):
        ctrl(state, prior=PriorQuery(BrokenPrior(), state, None))
    assert finished == [True]


def test_a_query_of_the_wrong_shape_is_named_like_a_plan():
    class ShortPrior(LinearPrior):
        def forward(self, state, scene):
            return super().forward(state, scene)[:, :-1]

    state = torch.randn(B, NU, dtype=torch.float64)
    ctrl = controller(schemes.ProxPI(alpha=2.0), rollout_cost())
    ctrl.reset(B, seeds=range(B))
    with pytest.raises(ValueError, match="prior"):
        ctrl(state, prior=PriorQuery(ShortPrior(), state, None))


def test_a_query_with_log_prob_hands_residual_mppi_its_likelihood():
    prior, state = LinearPrior(), torch.randn(B, NU, dtype=torch.float64)
    prior.log_prob = lambda s, scene, V: -(V - prior(s, scene).unsqueeze(1)).square().sum(dim=(-2, -1))
    plan = PriorQuery(prior, state, None, with_log_prob=True)()
    assert isinstance(plan, PriorPlan) and plan.log_prob(torch.zeros(B, K, T, NU, dtype=torch.float64)).shape == (B, K)


def test_run_beside_returns_both_and_raises_either_error():
    assert run_beside(lambda: 1, lambda: 2) == (1, 2)
    with pytest.raises(ValueError, match="background"):
        run_beside(lambda: (_ for _ in ()).throw(ValueError("background")), lambda: 2)
    ran = []
    with pytest.raises(KeyError, match="foreground"):
        run_beside(lambda: ran.append("background"), lambda: (_ for _ in ()).throw(KeyError("foreground")))
    assert ran == ["background"]


def test_run_beside_called_from_its_own_worker_runs_in_turn():
    # A prior that itself runs an update beside a rollout must not wait on the one worker it occupies.
    assert run_beside(lambda: run_beside(lambda: 1, lambda: 2), lambda: 3) == ((1, 2), 3)
