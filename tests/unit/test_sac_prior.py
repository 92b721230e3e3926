"""The SAC prior's actor, checkpoint, horizon rollout and training plumbing, on a torch point-mass task."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_module
from torch import Tensor
from torch.distributions import AffineTransform, Independent, Normal, TanhTransform, TransformedDistribution

from torch_proxpi.contract.task import Env, EpisodeTrace
from torch_proxpi.priors import ClosedLoopPolicyPrior, TanhGaussianActor, load_actor, load_sac_prior, save_actor
from torch_proxpi.priors.goal_env import GoalReward
from torch_proxpi.priors.prior_only import run_prior_only
from torch_proxpi.priors.sac_checkpoint import sac_checkpoint_path
from torch_proxpi.tasks.metrics import progress
from torch_proxpi.tasks.planar_task import PlanarMujocoTask, PlanarScene

DT = 0.1
REWARD = GoalReward(progress=1.0, distance=0.1, control=0.01, precision=1.0, precision_length=0.05)


class PointMassDynamics:
    """x = (px, py, heading); the action (vx, vy, omega) is a body-frame velocity, like nav2d."""

    def step(self, state: Tensor, action: Tensor) -> Tensor:
        heading = state[..., 2]
        cos, sin = torch.cos(heading), torch.sin(heading)
        world_v = torch.stack([cos * action[..., 0] - sin * action[..., 1], sin * action[..., 0] + cos * action[..., 1]], -1)
        return torch.cat([state[..., :2] + DT * world_v, state[..., 2:] + DT * action[..., 2:]], -1)


class PointMassEnv(Env):
    def __init__(self, seeds, ood: bool):
        generator = torch.Generator().manual_seed(int(sum(seeds)) * 7919 + len(seeds))
        count = len(seeds)
        self._start = torch.cat([torch.rand(count, 2, generator=generator, dtype=torch.float64) * 2 - 1,
                                 torch.zeros(count, 1, dtype=torch.float64)], -1)
        goal = torch.rand(count, 2, generator=generator, dtype=torch.float64) * 2 - 1
        midpoint = (self._start[:, :2] + goal) / 2
        obstacles = torch.cat([midpoint, torch.full((count, 1), 0.2, dtype=torch.float64)], -1)[:, None]
        self.scene = PlanarScene(goal, obstacles if ood else obstacles[:, :0])
        self._dynamics = PointMassDynamics()
        self.reset()

    @property
    def batch_size(self) -> int:
        return self._start.shape[0]

    @property
    def action_dim(self) -> int:
        return 3

    def reset(self) -> Tensor:
        self._states = [self._start.clone()]
        self._collision_step = torch.full((self.batch_size,), -1)
        return self.state()

    def step(self, action: Tensor) -> Tensor:
        state = self._dynamics.step(self._states[-1], action.to(torch.float64))
        self._states.append(state)
        centres, radii = self.scene.obstacles[..., :2], self.scene.obstacles[..., 2]
        inside = ((state[:, None, :2] - centres).norm(dim=-1) < radii).any(-1)
        self._collision_step[inside & (self._collision_step < 0)] = len(self._states) - 1
        return self.state()

    def state(self) -> Tensor:
        return self._states[-1].clone()

    def collided(self) -> Tensor:
        return self._collision_step >= 0

    def trace(self) -> EpisodeTrace:
        states = torch.stack(self._states, dim=1)
        return EpisodeTrace(states, {"positions": states[..., :2]}, self.collided(), self._collision_step.clone())


class PointMassTask:
    name = "point_mass"
    action_dim = 3
    control_dt = DT
    episode_steps = 40

    def action_bounds(self) -> tuple[Tensor, Tensor]:
        return torch.tensor([-1.0, -1.0, -2.0]), torch.tensor([1.0, 1.0, 2.0])

    def make_env(self, seeds, ood: bool) -> PointMassEnv:
        return PointMassEnv(list(seeds), ood)

    def dynamics(self) -> PointMassDynamics:
        return PointMassDynamics()

    def prior_parameters(self) -> None:
        return None  # a test task: nothing to check a checkpoint against

    def observation(self, state: Tensor, scene: PlanarScene) -> Tensor:
        goal = scene.goal.to(state).reshape(state.shape[0], *[1] * (state.dim() - 2), 2)
        offset = goal - state[..., :2]
        heading = state[..., 2:3]
        return torch.cat([offset, torch.cos(heading), torch.sin(heading)], -1)

    def progress(self, trace: EpisodeTrace, scene: PlanarScene) -> Tensor:
        errors = PlanarMujocoTask.position_errors(trace, scene)
        return progress(errors[:, 1:], errors[:, 0], trace.collided)

    @staticmethod
    def position_error(env: PointMassEnv) -> Tensor:
        return (env.state()[:, :2] - env.scene.goal).norm(dim=-1)


def make_actor(seed: int = 0, low=(-1.0, -1.0, -2.0), high=(1.0, 1.0, 2.0), obs_dim: int = 4) -> TanhGaussianActor:
    torch.manual_seed(seed)
    actor = TanhGaussianActor(obs_dim, torch.tensor(low), torch.tensor(high), net_arch=(16, 16))
    with torch.no_grad():  # a wider mean and std than the default init, so the tests see the tails
        actor.mu.weight.mul_(5)
        actor.log_std.bias.fill_(-0.5)
    return actor


def reference_distribution(actor: TanhGaussianActor, obs: Tensor):
    mu, log_std = actor.gaussian_params(obs)
    transforms = [TanhTransform(), AffineTransform(actor.action_center, actor.action_half_range)]
    return Independent(TransformedDistribution(Normal(mu, log_std.exp()), transforms), 1)


# --- actor ------------------------------------------------------------------------------------


def test_log_prob_matches_torch_distributions():
    actor = make_actor(low=(-1.0, 0.0, -3.0), high=(1.0, 4.0, 1.0))
    obs = torch.randn(256, 4)
    with torch.no_grad():
        reference = reference_distribution(actor, obs)
        actions = reference.sample()
        inside = ((actions - actor.action_center).abs() < 0.999 * actor.action_half_range).all(-1)
        torch.testing.assert_close(actor.log_prob(obs, actions)[inside], reference.log_prob(actions)[inside],
                                   rtol=1e-4, atol=1e-4)


def test_log_prob_integrates_to_one_over_the_bounds():
    actor = make_actor(low=(-3.0,), high=(5.0,), obs_dim=2)
    grid = torch.linspace(-3.0, 5.0, 200_001, dtype=torch.float64)[1:-1, None]
    for obs in torch.randn(5, 2):
        with torch.no_grad():
            density = actor.log_prob(obs.expand(grid.shape[0], 2), grid).double().exp()
        assert torch.trapezoid(density, grid[:, 0]).item() == pytest.approx(1.0, abs=2e-3)


def test_monte_carlo_mean_of_the_policy_matches_its_density():
    actor = make_actor(low=(-3.0,), high=(5.0,), obs_dim=2)
    obs = torch.randn(1, 2)
    with torch.no_grad():
        mu, log_std = actor.gaussian_params(obs)
        samples = actor.action_center + actor.action_half_range * torch.tanh(mu + log_std.exp() * torch.randn(400_000, 1))
        grid = torch.linspace(-3.0, 5.0, 100_001)[1:-1, None]
        density = actor.log_prob(obs.expand(grid.shape[0], 2), grid).exp()
    assert samples.mean().item() == pytest.approx(torch.trapezoid(density * grid[:, 0], grid[:, 0]).item(), abs=0.02)


def test_log_prob_is_finite_with_finite_gradients_on_and_beyond_the_bounds():
    actor = make_actor()
    obs = torch.randn(4, 4)
    low, high = actor.action_low, actor.action_high
    actions = torch.stack([low, high, 2 * high, 2 * low]).requires_grad_(True)
    log_prob = actor.log_prob(obs, actions)
    log_prob.sum().backward()
    assert torch.isfinite(log_prob).all()
    assert all(torch.isfinite(p.grad).all() for p in actor.parameters())


def test_deterministic_action_is_inside_the_bounds_and_squashes_the_mean():
    actor = make_actor()
    obs = torch.randn(64, 4) * 10
    action = actor(obs)
    mu, _ = actor.gaussian_params(obs)
    assert ((action >= actor.action_low) & (action <= actor.action_high)).all()
    torch.testing.assert_close(action, actor.action_center + actor.action_half_range * torch.tanh(mu))


def test_actor_rejects_bad_shapes_and_bounds():
    actor = make_actor()
    with pytest.raises(ValueError, match=r"expected \[\.\.\., 4\]"):
        actor(torch.zeros(2, 5))
    with pytest.raises(ValueError, match=r"expected \[\.\.\., 3\]"):
        actor.log_prob(torch.zeros(2, 4), torch.zeros(2, 2))
    with pytest.raises(ValueError, match="high > low"):
        TanhGaussianActor(4, torch.tensor([1.0]), torch.tensor([1.0]))
    with pytest.raises(ValueError, match="activation='gelu'"):
        TanhGaussianActor(4, torch.tensor([-1.0]), torch.tensor([1.0]), activation="gelu")


# --- SB3 export and checkpoint ----------------------------------------------------------------


def test_export_from_sb3_reproduces_its_actions_and_log_probs():
    from stable_baselines3 import SAC

    from torch_proxpi.priors.goal_env import GoalReachingGymEnv
    from torch_proxpi.priors.sb3_export import actor_from_sb3

    env = GoalReachingGymEnv(PointMassTask(), REWARD, episode_steps=10, first_episode_seed=0)
    model = SAC("MlpPolicy", env, policy_kwargs={"net_arch": [32, 32]}, seed=0, device="cpu")
    actor = actor_from_sb3(model)
    obs = torch.randn(32, 4)
    with torch.no_grad():
        sb3_scaled = model.actor(obs, deterministic=True)
        expected = torch.as_tensor(model.policy.unscale_action(sb3_scaled.numpy()))
        torch.testing.assert_close(actor(obs), expected)
        sampled, sb3_log_prob = model.actor.action_log_prob(obs)
        unscaled = torch.as_tensor(model.policy.unscale_action(sampled.numpy()))
        # SB3 scores the [-1, 1] action; ours is in the bound units, so it adds -log(half range).
        torch.testing.assert_close(actor.log_prob(obs, unscaled),
                                   sb3_log_prob - actor.action_half_range.log().sum(), rtol=1e-3, atol=1e-3)


def test_checkpoint_round_trip(tmp_path: Path):
    actor = make_actor()
    path = save_actor(tmp_path / "prior.pt", actor, "point_mass", {"note": "test"})
    loaded = load_actor(path, expected_task="point_mass")
    obs, actions = torch.randn(8, 4), torch.rand(8, 3) - 0.5
    with torch.no_grad():
        torch.testing.assert_close(loaded(obs), actor(obs))
        torch.testing.assert_close(loaded.log_prob(obs, actions), actor.log_prob(obs, actions))
    assert loaded.net_arch == [16, 16]
    assert path.stat().st_size < 100_000


def test_checkpoint_of_another_task_or_format_is_rejected(tmp_path: Path):
    path = save_actor(tmp_path / "prior.pt", make_actor(), "point_mass", {})
    with pytest.raises(ValueError, match="'point_mass', expected 'nav2d'"):
        load_actor(path, expected_task="nav2d")
    torch.save({"format": "something else"}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="format 'something else'"):
        load_actor(tmp_path / "other.pt")


def test_a_checkpoint_loads_only_on_the_task_parameters_it_was_trained_on(tmp_path: Path):
    trained = {"control_dt": 0.1, "robot": {"mass": 65.0, "footprint": [0.73, 0.61]}}
    path = save_actor(tmp_path / "prior.pt", make_actor(), "point_mass", {}, task_parameters=trained)
    load_actor(path, "point_mass", trained)
    edited = {"control_dt": 0.1, "robot": {"mass": 70.0, "footprint": [0.73, 0.61]}}
    with pytest.raises(ValueError, match=r"robot.mass: 65.0 \(trained\) vs 70.0 \(task\).*allow_task_mismatch=true"):
        load_actor(path, "point_mass", edited)
    load_actor(path, "point_mass", edited, allow_task_mismatch=True)
    unrecorded = save_actor(tmp_path / "old.pt", make_actor(), "point_mass", {})
    with pytest.raises(ValueError, match="records no task parameters"):
        load_actor(unrecorded, "point_mass", edited)


def test_the_committed_priors_match_the_app_task_configs():
    from hydra.utils import instantiate

    with initialize_config_module(config_module="torch_proxpi.conf", version_base=None):
        for name in ("nav2d", "reach2d"):
            task = instantiate(compose(config_name="config", overrides=[f"task={name}"]).task, _convert_="all")
            load_sac_prior(task, horizon=2)
            edited = instantiate(compose(config_name="config", overrides=[f"task={name}", "task.control_dt=0.2"]).task,
                                 _convert_="all")
            with pytest.raises(ValueError, match=r"control_dt: 0.0?5?1?.*\(trained\) vs 0.2 \(task\)"):
                load_sac_prior(edited, horizon=2)


def test_missing_checkpoint_error_names_the_training_command():
    with pytest.raises(FileNotFoundError, match="python -m torch_proxpi.priors.train_sac task=no_such_task"):
        sac_checkpoint_path("no_such_task")

    class UntrainedTask(PointMassTask):
        name = "no_such_task"

    with pytest.raises(FileNotFoundError, match="train_sac task=no_such_task"):
        load_sac_prior(UntrainedTask(), horizon=5)


def test_prior_config_builds_the_horizon_prior(tmp_path: Path):
    from hydra.utils import instantiate

    from torch_proxpi.app.build import learned_prior_config

    path = save_actor(tmp_path / "prior.pt", make_actor(), "point_mass", {})
    with initialize_config_module(config_module="torch_proxpi.conf", version_base=None):
        cfg = compose(config_name="prior/sac", overrides=[f"prior.checkpoint={path}"])
    prior = instantiate(learned_prior_config(cfg.prior), task=PointMassTask(), horizon=7)
    assert isinstance(prior, ClosedLoopPolicyPrior)
    assert prior(torch.zeros(2, 3), PlanarScene(torch.ones(2, 2), torch.zeros(2, 0, 3))).shape == (2, 7, 3)


# --- horizon prior ----------------------------------------------------------------------------


def make_horizon_prior(horizon: int = 6) -> ClosedLoopPolicyPrior:
    task = PointMassTask()
    return ClosedLoopPolicyPrior(make_actor(), task.dynamics(), task.observation, horizon)


def problems(batch: int) -> tuple[Tensor, PlanarScene]:
    generator = torch.Generator().manual_seed(batch)
    goal = torch.randn(batch, 2, generator=generator)
    return torch.randn(batch, 3, generator=generator), PlanarScene(goal, torch.zeros(batch, 0, 3))


def test_horizon_prior_rolls_the_mean_action_through_the_twin():
    prior = make_horizon_prior()
    state, scene = problems(4)
    plan = prior(state, scene)
    assert plan.shape == (4, 6, 3)
    expected_state = state
    for t in range(6):
        torch.testing.assert_close(plan[:, t], prior.policy(prior.observation(expected_state, scene)))
        expected_state = prior.dynamics.step(expected_state, plan[:, t])


def test_horizon_prior_is_differentiable_in_the_policy_parameters():
    prior = make_horizon_prior()
    state, scene = problems(3)
    prior(state, scene).square().sum().backward()
    # the mean action does not depend on the log_std head
    gradients = [p.grad for name, p in prior.policy.named_parameters() if not name.startswith("log_std")]
    assert all(g is not None and torch.isfinite(g).all() for g in gradients)
    assert sum(g.abs().sum() for g in gradients) > 0


def test_batched_horizon_prior_equals_each_problem_alone():
    prior = make_horizon_prior()
    state, scene = problems(5)
    samples = torch.randn(5, 4, 6, 3) * 0.5
    with torch.no_grad():
        batched_plan, batched_log_prob = prior(state, scene), prior.log_prob(state, scene, samples)
        for b in range(5):
            torch.testing.assert_close(batched_plan[b:b + 1], prior(state[b:b + 1], scene.select([b])))
            torch.testing.assert_close(batched_log_prob[b:b + 1],
                                       prior.log_prob(state[b:b + 1], scene.select([b]), samples[b:b + 1]))


def test_sequence_log_prob_sums_the_policy_along_the_sample_own_states():
    prior = make_horizon_prior()
    state, scene = problems(2)
    samples = torch.randn(2, 3, 6, 3) * 0.5
    with torch.no_grad():
        log_prob = prior.log_prob(state, scene, samples)
        assert log_prob.shape == (2, 3)
        for b in range(2):
            for k in range(3):
                x, total = state[b], torch.zeros(())
                for t in range(6):
                    total = total + prior.policy.log_prob(prior.observation(x[None], scene.select([b]))[0], samples[b, k, t])
                    x = prior.dynamics.step(x, samples[b, k, t])
                torch.testing.assert_close(log_prob[b, k], total)


def test_prior_plan_is_more_likely_than_perturbed_sequences():
    prior = make_horizon_prior()
    state, scene = problems(3)
    generator = torch.Generator().manual_seed(0)
    with torch.no_grad():
        plan = prior(state, scene)
        samples = torch.stack([plan, plan + 0.3 * torch.randn(plan.shape, generator=generator)], dim=1)
        log_prob = prior.log_prob(state, scene, samples)
    assert (log_prob[:, 0] > log_prob[:, 1]).all()


def test_horizon_prior_follows_the_module_to_another_dtype():
    prior = make_horizon_prior().double()
    state, scene = problems(2)
    plan = prior(state.double(), scene.to('cpu', torch.float64))
    assert plan.dtype == torch.float64
    assert prior.log_prob(state.double(), scene.to('cpu', torch.float64), plan[:, None]).dtype == torch.float64


def test_horizon_prior_rejects_bad_shapes():
    prior = make_horizon_prior()
    state, scene = problems(2)
    with pytest.raises(ValueError, match=r"horizon=0"):
        ClosedLoopPolicyPrior(prior.policy, prior.dynamics, prior.observation, 0)
    with pytest.raises(ValueError, match=r"state has shape \(3,\), expected \[B, nx\]"):
        prior(state[0], scene)
    with pytest.raises(ValueError, match=r"scene: expected 2 problems in every field, got \{'goal': 3"):
        prior(state, scene.select([0, 1, 1]))
    with pytest.raises(ValueError, match=r"samples have shape \(2, 6, 3\)"):
        prior.log_prob(state, scene, torch.zeros(2, 6, 3))


# --- progress, gym adapter, training ----------------------------------------------------------


def test_prior_only_rollout_scores_a_goal_seeking_policy():
    task = PointMassTask()

    def straight_to_goal(obs: Tensor) -> Tensor:  # heading stays 0, so body frame = world frame
        return torch.cat([(obs[..., :2] / DT).clamp(-1, 1), torch.zeros_like(obs[..., :1])], -1)

    straight_to_goal.action_dim = 3
    prior = ClosedLoopPolicyPrior(straight_to_goal, task.dynamics(), task.observation, horizon=1)
    free = run_prior_only(task, prior, range(6), ood=False)
    blocked = run_prior_only(task, prior, range(6), ood=True)
    assert (free.progress > 0.99).all() and not free.collided.any()
    assert blocked.collided.all() and (blocked.progress == 0).all()


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_gym_adapter_passes_the_gymnasium_checker():
    from gymnasium.utils.env_checker import check_env

    from torch_proxpi.priors.goal_env import GoalReachingGymEnv

    env = GoalReachingGymEnv(PointMassTask(), REWARD, episode_steps=5, first_episode_seed=1000)
    check_env(env, skip_render_check=True)
    first, _ = env.reset(seed=3)
    second, _ = env.reset()
    again, _ = env.reset(seed=3)
    assert not (first == second).all() and (first == again).all()


def test_gym_reward_follows_its_formula_and_episodes_truncate():
    from torch_proxpi.priors.goal_env import GoalReachingGymEnv

    env = GoalReachingGymEnv(PointMassTask(), REWARD, episode_steps=2, first_episode_seed=0)
    obs, _ = env.reset(seed=0)
    action = np.array([0.5, -0.5, 1.0], dtype=np.float32)
    before = float(np.linalg.norm(obs[:2]))
    obs, reward, terminated, truncated, info = env.step(action)
    after = info["position_error"]
    expected = (REWARD.progress * (before - after) - REWARD.distance * after
                - REWARD.control * (0.25 + 0.25 + 0.25) + REWARD.precision * np.exp(-after / REWARD.precision_length))
    assert reward == pytest.approx(expected, rel=1e-5)
    assert not terminated and not truncated
    assert env.step(action)[3]
    with pytest.raises(ValueError, match="episode_steps=0"):
        GoalReachingGymEnv(PointMassTask(), REWARD, episode_steps=0, first_episode_seed=0)


def test_training_is_reproducible_and_exports_a_loadable_actor(tmp_path: Path):
    from torch_proxpi.priors.train_sac import train_actor

    with initialize_config_module(config_module="torch_proxpi.conf", version_base=None):
        cfg = compose(config_name="train_sac", overrides=[
            "total_timesteps=150", "sac.learning_starts=50", "sac.batch_size=32", "sac.net_arch=[8,8]",
        ])
    first, wall_s = train_actor(PointMassTask(), cfg)
    second, _ = train_actor(PointMassTask(), cfg)
    assert wall_s > 0
    for name, value in first.state_dict().items():
        torch.testing.assert_close(value, second.state_dict()[name])
    loaded = load_actor(save_actor(tmp_path / "p.pt", first, "point_mass", {}), expected_task="point_mass")
    obs = torch.randn(3, 4)
    torch.testing.assert_close(loaded(obs), first(obs))
