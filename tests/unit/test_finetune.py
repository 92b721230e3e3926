"""Fine-tuning a prior through the controller: exact gradients, a descent step, the controller's own state."""
import pytest
import torch

from torch_proxpi import MPPI, schemes
from torch_proxpi.app.runner import TaskCost
from torch_proxpi.contract.planning import TwinPlanningModel
from torch_proxpi.finetune import (ActionDistillation, ControllerOutput, NominalDistillation, NominalTaskCost,
                                   PriorFineTuner, ThroughController, WeightedObjective)
from torch_proxpi.priors.closed_loop import ClosedLoopPolicyPrior
from torch_proxpi.priors.tanh_gaussian_actor import TanhGaussianActor
from torch_proxpi.shift import shift_nominal
from torch_proxpi.tasks.nav2d import Nav2DTask
from torch_proxpi.tasks.planar_task import PlanarScene

B, K, T = 3, 16, 6
SEEDS = [3, 4, 5]


def problem(dtype=torch.float64, device="cpu"):
    """nav2d twin with an obstacle between start and goal, a small random SAC-shaped prior, ProxPI."""
    torch.manual_seed(0)
    task = Nav2DTask()
    low, high = task.action_bounds()
    actor = TanhGaussianActor(task.obs_dim, low, high, net_arch=(8,))
    prior = ClosedLoopPolicyPrior(actor, task.dynamics(), task.observation, T).to(device, dtype)
    state = torch.zeros(B, 6, dtype=dtype, device=device)
    state[:, 0] = torch.tensor([0.0, 0.2, -0.3])
    scene = PlanarScene(goal=torch.tensor([[2.0, 0.5], [1.5, -1.0], [2.5, 0.0]]),
                        obstacles=torch.tensor([[[0.8, 0.3, 0.3]], [[0.7, -0.4, 0.3]], [[1.2, 0.1, 0.3]]]))
    scene = scene.to(device, dtype)
    controller = MPPI(T, 3, K, 0.15, 0.1, scheme=schemes.ProxPI(alpha=2.0), action_low=low, action_high=high,
                      dtype=dtype).to(device)
    cost = TaskCost(task, TwinPlanningModel(task.dynamics(), 6, 3), scene)
    return task, prior, controller, cost, state, scene


def used_parameters(prior):
    """The actor's mean path (its log_std head plays no part in the deterministic plan)."""
    return [p for name, p in prior.named_parameters() if "log_std" not in name]


def loss_at(stepper, loss, state, scene):
    stepper.reset(B, SEEDS)
    return loss(stepper.step(state, scene), state, scene)


def make(loss_name, task):
    return {"task_cost": lambda: NominalTaskCost(task), "weighted_objective": WeightedObjective,
            "distill_actions": ActionDistillation}[loss_name]()


@pytest.mark.parametrize("loss_name", ["task_cost", "weighted_objective"])
def test_gradient_wrt_prior_parameters_matches_finite_differences(loss_name):
    """The total derivative of each through-controller loss w.r.t. the prior's weights, through the MPPI
    weights (float64): S_twin(U_next), and sum_k w_k S_k with MuJoCo-like constant sample costs."""
    task, prior, controller, cost, state, scene = problem()
    loss = make(loss_name, task)
    stepper = ThroughController(controller, prior, cost)
    parameters = used_parameters(prior)
    value = loss_at(stepper, loss, state, scene)
    gradients = torch.autograd.grad(value, parameters)
    direction = [torch.randn_like(p) for p in parameters]
    analytic = sum((g * d).sum() for g, d in zip(gradients, direction))

    def shifted(h):
        with torch.no_grad():
            for p, d in zip(parameters, direction):
                p.add_(h * d)
        try:
            with torch.no_grad():
                return loss_at(stepper, loss, state, scene)
        finally:
            with torch.no_grad():
                for p, d in zip(parameters, direction):
                    p.sub_(h * d)

    h = 1e-6
    numeric = (shifted(h) - shifted(-h)) / (2 * h)
    assert analytic.abs() > 1e-6  # the path through the weights is not trivially zero
    assert torch.allclose(analytic, numeric, rtol=1e-5, atol=1e-9), (analytic, numeric)


def test_distillation_takes_the_controller_output_as_a_constant_label():
    task, prior, controller, cost, state, scene = problem()
    stepper = ThroughController(controller, prior, cost)
    stepper.reset(B, SEEDS)
    output = stepper.step(state, scene)
    parameters = used_parameters(prior)
    for loss, label, plan in ((NominalDistillation(), output.nominal, output.prior),
                              (ActionDistillation(), output.action, output.prior[:, 0])):
        got = torch.autograd.grad(loss(output, state, scene), parameters, retain_graph=True)
        expected = torch.autograd.grad((plan - label.detach()).square().flatten(1).sum(1).mean(), parameters,
                                       retain_graph=True)
        assert all(torch.allclose(g, e) for g, e in zip(got, expected))


def test_the_task_cost_gradient_passes_through_the_controller_weights():
    """With alpha = 0 the update ignores U_p, so a loss on it has no gradient to the prior: refused clearly."""
    task, prior, controller, cost, state, scene = problem()
    controller.scheme = schemes.ProxPI(alpha=0.0)
    tuner = PriorFineTuner(ThroughController(controller, prior, cost), NominalTaskCost(task),
                           torch.optim.SGD(prior.parameters(), lr=1e-3))
    tuner.stepper.reset(B, SEEDS)
    with pytest.raises(ValueError, match="does not depend on the prior"):
        tuner.step(state, scene)


def test_the_weighted_objective_gradient_is_a_covariance_tilt_plus_the_pull_towards_the_update():
    """d/dU_p sum_k w_k J_k = (2 alpha / lambda) sum_k w_k J_k (V_k - U_next) - 2 alpha (U_next - U_p) for ProxPI."""
    task, prior, controller, cost, state, scene = problem()
    plan = torch.randn(B, T, 3, dtype=torch.float64, requires_grad=True)
    controller.reset(B, seeds=SEEDS)
    improved, info = controller.improve(lambda v: cost(state, v.detach()), controller.nominal, plan,
                                        controller.generators)
    value = WeightedObjective()(ControllerOutput(improved[:, 0], improved, plan, info), state, scene)
    (gradient,) = torch.autograd.grad(value, plan)
    alpha, lam = 2.0, 0.1
    w, J, V, U = info["weights"].detach(), info["objective"].detach(), info["samples"], improved.detach()
    tilt = (2 * alpha / lam) * (w[..., None, None] * J[..., None, None] * (V - U[:, None])).sum(1)
    expected = (tilt - 2 * alpha * (U - plan.detach())) / B
    assert torch.allclose(gradient, expected, rtol=1e-8, atol=1e-10)


def test_the_weighted_objective_is_bounded_below_as_the_prior_runs_off():
    """A prior far from every sample pays for its distance (the proximal term), so the loss has a minimum."""
    task, prior, controller, cost, state, scene = problem()
    controller.reset(B, seeds=SEEDS)
    base = torch.zeros(B, T, 3, dtype=torch.float64)
    values = []
    for scale in (1.0, 10.0, 100.0):
        improved, info = controller.improve(lambda v: cost(state, v.detach()), controller.nominal,
                                            base + scale, controller.generators)
        values.append(float(WeightedObjective()(ControllerOutput(improved[:, 0], improved, base + scale, info),
                                                state, scene)))
    assert values[0] < values[1] < values[2]  # the prior's distance is paid for, not rewarded


@pytest.mark.parametrize("loss_name", ["task_cost", "weighted_objective", "distill_actions"])
def test_one_step_lowers_the_loss_on_a_fixed_batch(loss_name):
    task, prior, controller, cost, state, scene = problem()
    loss = make(loss_name, task)
    stepper = ThroughController(controller, prior, cost)
    before = loss_at(stepper, loss, state, scene)
    (gradient_norm_sq,) = [sum(g.square().sum() for g in torch.autograd.grad(before, used_parameters(prior)))]
    # A small gradient step, meant to remove 0.01% of the loss to first order.
    lr = float(1e-4 * before.detach() / gradient_norm_sq)
    tuner = PriorFineTuner(stepper, loss, torch.optim.SGD(prior.parameters(), lr=lr))
    stepper.reset(B, SEEDS)
    step = tuner.step(state, scene)
    assert step.loss == pytest.approx(float(before.detach())) and step.grad_norm > 0
    with torch.no_grad():
        after = loss_at(stepper, loss, state, scene)
    assert after < before * (1 - 0.5e-4)


def test_the_controller_keeps_its_own_state_exactly_as_in_closed_loop(device):
    task, prior, controller, cost, state, scene = problem(torch.float32, device)
    reference = MPPI(T, 3, K, 0.15, 0.1, scheme=schemes.ProxPI(alpha=2.0), action_low=controller.action_low,
                     action_high=controller.action_high, rollout_cost=cost).to(device)
    tuner = PriorFineTuner(ThroughController(controller, prior, cost), NominalTaskCost(task),
                           torch.optim.SGD(prior.parameters(), lr=0.0))  # lr 0: the prior stays the same
    tuner.stepper.reset(B, SEEDS)
    reference.reset(B, seeds=SEEDS)
    for _ in range(3):
        step = tuner.step(state, scene)
        with torch.no_grad():
            action, info = reference(state, prior=prior(state, scene))
        assert step.action.device.type == device.type and not step.action.requires_grad
        assert torch.allclose(step.action, action, atol=1e-5)
        assert not controller.nominal.requires_grad
        assert torch.allclose(controller.nominal, shift_nominal(info["nominal"]), atol=1e-5)
        state = task.dynamics().step(state, action)


def test_under_no_grad_nothing_is_recorded_and_nothing_changes(device):
    task, prior, controller, cost, state, scene = problem(torch.float32, device)
    tuner = PriorFineTuner(ThroughController(controller, prior, cost), NominalTaskCost(task),
                           torch.optim.SGD(prior.parameters(), lr=1.0))
    before = [p.detach().clone() for p in prior.parameters()]
    tuner.stepper.reset(B, SEEDS)
    with torch.no_grad():
        output = tuner.stepper.step(state, scene)
        step = tuner.step(state, scene)
    assert not output.nominal.requires_grad and not output.prior.requires_grad
    assert step.grad_norm is None and step.loss > 0
    assert all(p.grad is None for p in prior.parameters())
    assert all(torch.equal(p, q) for p, q in zip(prior.parameters(), before))


def test_the_sample_costs_are_constants_even_for_a_prior_centred_scheme():
    """Warm-start's samples depend on U_p; their costs are still evaluated without a graph (as MuJoCo must)."""
    task, prior, controller, cost, state, scene = problem()
    controller.scheme = schemes.WarmStart()
    seen = []

    def recording_cost(s, samples):
        seen.append((torch.is_grad_enabled(), samples.requires_grad))
        return cost(s, samples)

    stepper = ThroughController(controller, prior, recording_cost)
    stepper.reset(B, SEEDS)
    output = stepper.step(state, scene)
    assert seen == [(False, False)] and output.nominal.requires_grad


def test_bad_configuration_is_refused_with_its_reason():
    task, prior, controller, cost, state, scene = problem()
    with pytest.raises(ValueError, match="max_grad_norm"):
        PriorFineTuner(ThroughController(controller, prior, cost), ActionDistillation(),
                       torch.optim.SGD(prior.parameters(), lr=1.0), max_grad_norm=0.0)
    with pytest.raises(ValueError, match="reset"):
        ThroughController(controller, prior, cost).step(state, scene)
    for p in prior.parameters():
        p.requires_grad_(False)
    with pytest.raises(ValueError, match="no trainable parameters"):
        PriorFineTuner(ThroughController(controller, prior, cost), ActionDistillation(),
                       torch.optim.SGD([torch.zeros(1, requires_grad=True)], lr=1.0))
