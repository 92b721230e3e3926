"""controller.backend=warp against mujoco.rollout, on Warp's CPU device: the same predictions from the same full
physics state (FR3, Go2, G1), the FR3's per-seed sphere where the plant has it, and a short closed-loop episode
per robot through the app that plays out like the C backend's.

The first MJWarp rollout of a model compiles its kernels (minutes on a busy 2-core machine; Warp caches them in
~/.cache/warp, so a later run only loads them): one module-scoped planning model per robot serves every test.
"""
import json
import subprocess
import sys
import time

import mujoco
import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_module
from hydra.utils import instantiate

from torch_proxpi.tasks.fr3.model_spec import SENSORS

pytest.importorskip("mujoco_warp")
pytestmark = pytest.mark.integration

B, K, T = 2, 3, 5  # two seeds (two FR3 spheres), a few samples, a short horizon
# Largest |warp - mujoco| over the horizon, float32 against float64. Measured (FR3, Go2, G1): qpos 5e-7, 5e-6,
# 7e-7; qvel 5e-6, 3e-4, 3e-5; sensors 3e-7, 5e-6, 4e-4; about 10x margin.
TOLERANCE = {"qpos": 1e-4, "qvel": 5e-3, "sensors": 3e-3}
COST_RTOL = 1e-4


def make_task(name: str):
    with initialize_config_module("torch_proxpi.conf", version_base=None):
        cfg = compose("config", overrides=[f"task={name}", "task.ood=true"])
    return instantiate(cfg.task, _convert_="all")


class Rollouts:
    """One robot's plant, its two planning models and a moving start state."""

    def __init__(self, name: str):
        self.name = name
        self.task = make_task(name)
        self.env = self.task.make_env(list(range(B)), ood=True)
        self.mujoco = self.task.make_planning_model(self.env, "mujoco")
        self.warp = self.task.make_planning_model(self.env, "warp")
        generator = torch.Generator().manual_seed(0)
        state = self.env.reset()
        self.nominal = self.task.initial_nominal(state, T)
        self.low, self.high = self.task.action_bounds()
        for _ in range(3):  # moving, and (the robots) on their feet's contacts
            state = self.env.step(self.nominal[:, 0] + 0.05 * torch.randn(self.nominal[:, 0].shape, generator=generator))
        self.state = state
        self.actions = self.sample(generator)
        start = time.perf_counter()
        self.warp.rollout(self.state, self.actions)
        self.first_rollout_s = time.perf_counter() - start  # compiling or loading the kernels

    def sample(self, generator, k: int = K) -> torch.Tensor:
        noise = 0.1 * torch.randn(B, k, T, self.nominal.shape[-1], generator=generator)
        return (self.nominal[:, None] + noise).clamp(self.low, self.high)

    def close(self):
        self.mujoco.close()
        self.warp.close()
        self.env.close()


@pytest.fixture(scope="module", params=["fr3_obstacle", "go2_rear", "g1_squat"])
def rollouts(request):
    pair = Rollouts(request.param)
    print(f"\n{request.param}: first warp rollout (kernel compile or cache load) {pair.first_rollout_s:.1f} s")
    yield pair
    pair.close()


def errors(pair: Rollouts, predicted_warp: torch.Tensor, predicted_c: torch.Tensor) -> dict[str, float]:
    error = (predicted_warp.double() - predicted_c.double()).abs()
    layout = pair.task.layout
    n = layout.size
    return {"qpos": layout.qpos(error[..., :n]).max().item(), "qvel": layout.qvel(error[..., :n]).max().item(),
            "sensors": error[..., n:].max().item()}


def test_predictions_agree_with_mujoco_rollout_from_the_same_physics_state(rollouts):
    c = rollouts.mujoco.rollout(rollouts.state, rollouts.actions)
    w = rollouts.warp.rollout(rollouts.state, rollouts.actions)
    assert w.shape == c.shape == (B, K, T, rollouts.warp.prediction_size) and w.dtype == rollouts.actions.dtype
    measured = errors(rollouts, w, c)
    print(f"\n{rollouts.name}: max |warp - mujoco| {measured}")
    assert all(measured[part] < TOLERANCE[part] for part in TOLERANCE), measured
    scene = rollouts.env.scene
    cost_c = rollouts.task.cost(rollouts.state, c, rollouts.actions, scene)
    cost_w = rollouts.task.cost(rollouts.state, w, rollouts.actions, scene)
    torch.testing.assert_close(cost_w, cost_c, rtol=COST_RTOL, atol=0.0)


def test_another_sample_count_reuses_the_model_and_still_agrees(rollouts):
    actions = rollouts.sample(torch.Generator().manual_seed(1), k=1)
    c = rollouts.mujoco.rollout(rollouts.state, actions)
    w = rollouts.warp.rollout(rollouts.state, actions)
    measured = errors(rollouts, w, c)
    assert all(measured[part] < TOLERANCE[part] for part in TOLERANCE), measured


def test_the_planning_model_refuses_inputs_of_another_batch(rollouts):
    with pytest.raises(ValueError, match="B=2"):
        rollouts.warp.rollout(rollouts.state[:1], rollouts.actions[:1])


def test_fr3_planner_sees_each_seeds_sphere_where_the_plant_has_it(rollouts):
    """Both worlds hold the same configuration next to seed 0's sphere: the plant's own model (mj_forward) and
    the warp planner read the same link-to-sphere distances in each world, and those differ between the worlds."""
    fr3_only(rollouts)
    q, plant_distances = configuration_near_sphere(rollouts, 0.005, 0.03)
    assert np.abs(plant_distances[0] - plant_distances[1]).max() > 0.01  # the seeds' spheres are apart
    state, hold = holding(rollouts, q)
    n = rollouts.task.layout.size
    distances = slice(n + SENSORS["obstacle_distance"].start, n + SENSORS["obstacle_distance"].stop)
    w = rollouts.warp.rollout(state, hold)[..., distances]
    c = rollouts.mujoco.rollout(state, hold)[..., distances]
    assert (w - c).abs().max() < TOLERANCE["sensors"]
    for b in range(B):  # one control period of holding still moves the links by well under a millimetre
        np.testing.assert_allclose(w[b, :, 0].double().numpy(), np.broadcast_to(plant_distances[b], (K, 7)), atol=1e-3)


def test_fr3_planner_touches_the_sphere_only_in_its_seeds_world(rollouts):
    """A configuration a few millimetres into seed 0's sphere: its contact pushes world 0's arm away from where
    world 1's (the same hold, clear of seed 1's sphere) goes, in the warp predictions as in mujoco.rollout's."""
    fr3_only(rollouts)
    q, plant_distances = configuration_near_sphere(rollouts, -0.01, -0.002)
    assert plant_distances[1].min() > 0.0
    state, hold = holding(rollouts, q)
    layout = rollouts.task.layout
    w, c = rollouts.warp.rollout(state, hold), rollouts.mujoco.rollout(state, hold)
    measured = errors(rollouts, w, c)
    assert all(measured[part] < TOLERANCE[part] for part in TOLERANCE), measured
    # world 1 holds the same configuration clear of its own sphere: what differs is seed 0's contact
    pushed = (layout.qpos(w[0]) - layout.qpos(w[1])).abs().max()
    print(f"\nfr3 touching seed 0's sphere: max |warp - mujoco| {measured}, contact's effect {pushed:.4f} rad")
    assert pushed > 1e-3, pushed


def fr3_only(rollouts):
    if rollouts.name != "fr3_obstacle":
        pytest.skip("the FR3 is the robot with per-seed geometry")


def configuration_near_sphere(rollouts, low: float, high: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """A configuration on seed 0's direct reach whose closest link is within [low, high] m of seed 0's sphere,
    and the plant's link distances [7] to each seed's sphere there."""
    problem = rollouts.task.problem(0, True)
    for fraction in np.linspace(0.5, 0.0, 101):  # from the sphere's centre back towards the start
        q = problem.start + fraction * (problem.goal_configuration - problem.start)
        plant_distances = [_plant_distances(model, q) for model in rollouts.env.models]
        if low < plant_distances[0].min() < high:
            return q, plant_distances
    pytest.fail(f"no configuration between the start and seed 0's sphere within [{low}, {high}] m of it")


def holding(rollouts, q: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """Both worlds at configuration q, at rest, and every sample holding it."""
    layout = rollouts.task.layout
    state = rollouts.env.state().clone()
    layout.qpos(state)[:] = torch.as_tensor(q, dtype=state.dtype)
    layout.qvel(state)[:] = 0.0
    return state, layout.qpos(state)[:, None, None, :].expand(B, K, T, -1).clone()


def _plant_distances(model: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
    """[7] the plant model's link-to-sphere distance sensors at configuration q (at rest)."""
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    return data.sensordata[SENSORS["obstacle_distance"]].copy()


# ---------------------------------------------------------------------- closed loop through the app
EPISODE = {"fr3_obstacle": ["task.ood=true", "seeds=2", "controller.K=8"],
           "go2_rear": ["prior=unitree", "seeds=1", "controller.K=8", "controller.T=10"],
           "g1_squat": ["prior=unitree", "seeds=1", "controller.K=8", "controller.T=10"]}
SIGNAL = {"fr3_obstacle": "ee_pos", "go2_rear": "base_height", "g1_squat": "base_height"}


@pytest.mark.parametrize("name", sorted(EPISODE))
def test_a_short_episode_through_the_app_plays_out_like_the_c_backend(tmp_path, name):
    """Both backends in one multirun (one process, kernels loaded once): the same samples, nearly the same costs,
    so the same actions and the same episode, within float32's effect on the weights."""
    done = subprocess.run([sys.executable, "-m", "torch_proxpi", "-m", f"task={name}", *EPISODE[name],
                           "task.episode_steps=5", "controller.backend=mujoco,warp", "diagnostics=false",
                           "show_progress=false", f"hydra.sweep.dir={tmp_path}", "hydra.sweep.subdir=${hydra.job.num}"],
                          capture_output=True, text=True, timeout=1200)
    assert done.returncode == 0, done.stderr[-3000:]
    runs = {}
    for job, backend in enumerate(("mujoco", "warp")):
        record = json.loads((tmp_path / str(job) / "results.json").read_text())
        assert record["backend"] == backend
        with np.load(tmp_path / str(job) / "diagnostics.npz") as arrays:
            runs[backend] = record, arrays[SIGNAL[name]]
    (c_record, c_signal), (w_record, w_signal) = runs["mujoco"], runs["warp"]
    print(f"\n{name}: progress mujoco {c_record['progress']} warp {w_record['progress']}, "
          f"max |{SIGNAL[name]} difference| {np.abs(w_signal - c_signal).max():.2e}")
    np.testing.assert_allclose(w_record["progress"], c_record["progress"], atol=1e-3)
    np.testing.assert_allclose(w_signal, c_signal, atol=1e-4)
    assert w_record["collisions"] == c_record["collisions"]
