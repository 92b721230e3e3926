"""The committed ACT checkpoint behind the Prior protocol: loads, predicts U_p [B, T, 7], stays differentiable."""
import json

import numpy as np
import pytest

pytest.importorskip("lerobot")
pytest.importorskip("mujoco_menagerie")
import mujoco  # noqa: E402
import torch  # noqa: E402

from torch_proxpi.contract.prior import Prior  # noqa: E402
from torch_proxpi.priors.act.evaluate import commanded_scene  # noqa: E402
from torch_proxpi.priors.act.prior import ACT_CHECKPOINT, ActPrior, load_act_prior, load_policy  # noqa: E402
from torch_proxpi.priors.act.train import TRAINING_RECORD  # noqa: E402
from torch_proxpi.tasks.fr3 import target_reach  # noqa: E402


@pytest.fixture(scope="module")
def policy():
    return load_policy()


@pytest.fixture(scope="module")
def states():
    """Full-physics states [3, 15] of three random starts, as the FR3 env hands them over."""
    model = target_reach.load_model()
    data = mujoco.MjData(model)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    rows = []
    for seed in range(3):
        data.qpos[:] = target_reach.sample_start(model, seed, data)
        data.qvel[:] = np.linspace(-0.2, 0.2, 7)
        row = np.zeros(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, data, row, spec)
        rows.append(row)
    return torch.tensor(np.stack(rows), dtype=torch.float32)


def _scene(goal):
    return commanded_scene(np.asarray(goal), 3)


def test_the_checkpoint_records_its_scenario():
    record = json.loads((ACT_CHECKPOINT / TRAINING_RECORD).read_text())
    scenario = record["scenario"]
    assert scenario["target_pos"] == target_reach.TARGET_POS.tolist()
    assert scenario["control_dt"] == target_reach.CONTROL_DT and scenario["chunk_size"] == 40
    assert "python -m torch_proxpi.priors.act.train" in record["command"]


def test_it_is_a_prior_of_the_protocol(policy):
    assert isinstance(ActPrior(policy, horizon=20), Prior)


def test_checkpoint_loads_and_predicts_the_chunk(policy, states):
    chunk = ActPrior(policy, horizon=40)(states, _scene(target_reach.TARGET_POS.tolist()))
    assert chunk.shape == (3, 40, 7) and chunk.dtype == torch.float32
    assert torch.isfinite(chunk).all()
    low, high = (torch.tensor(target_reach.load_model().jnt_range[:, i], dtype=torch.float32) for i in (0, 1))
    assert ((chunk > low - 0.1) & (chunk < high + 0.1)).all()  # joint targets, not normalised values


def test_the_prior_predicts_what_lerobots_predict_action_chunk_predicts(policy, states):
    observation = {"observation.state": states[:, 1:8], "observation.environment_state": states[:, 8:15]}
    torch.testing.assert_close(ActPrior(policy, horizon=40)(states), policy.predict_action_chunk(observation))


def test_a_shorter_horizon_is_the_first_part_of_the_chunk(policy, states):
    full = ActPrior(policy, horizon=40)(states)
    short = ActPrior(policy, horizon=20)(states)
    assert short.shape == (3, 20, 7)
    torch.testing.assert_close(short, full[:, :20])


def test_the_commanded_target_is_not_read(policy, states):
    prior = ActPrior(policy, horizon=20)
    trained = prior(states, _scene(target_reach.TARGET_POS.tolist()))
    switched = prior(states, _scene(target_reach.SWITCH_TARGET_POS.tolist()))
    torch.testing.assert_close(trained, switched, rtol=0, atol=0)


def test_gradients_reach_the_parameters_and_the_state(policy, states):
    prior = ActPrior(policy, horizon=20)
    state = states.clone().requires_grad_(True)
    prior(state).square().sum().backward()
    assert state.grad[:, 1:15].abs().sum() > 0
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in prior.parameters())
    prior.zero_grad(set_to_none=True)


def test_train_mode_keeps_predictions_deterministic(policy, states):
    prior = ActPrior(policy, horizon=10).train()
    assert not prior.policy.training
    torch.testing.assert_close(prior(states), prior(states), rtol=0, atol=0)


def test_double_states_give_double_plans(policy, states):
    chunk = ActPrior(policy, horizon=5)(states.double())
    assert chunk.dtype == torch.float64


@pytest.mark.parametrize("horizon", [0, 41])
def test_horizon_beyond_the_chunk_is_refused(policy, horizon):
    with pytest.raises(ValueError, match="1 <= T <= 40"):
        ActPrior(policy, horizon=horizon)


def test_a_state_without_the_joint_velocities_is_refused(policy, states):
    with pytest.raises(ValueError, match=r"nx >= 15"):
        ActPrior(policy, horizon=5)(states[:, :8])


def test_reset_checks_one_seed_per_problem(policy):
    prior = ActPrior(policy, horizon=5)
    prior.reset(2, [0, 1])
    with pytest.raises(ValueError, match="one seed per problem"):
        prior.reset(2, [0])


def test_the_factory_refuses_a_task_that_is_not_the_fr3():
    from torch_proxpi.tasks.nav2d.task import Nav2DTask

    with pytest.raises(ValueError, match="action_dim=3"):
        load_act_prior(Nav2DTask(), horizon=20)


def test_a_missing_checkpoint_names_the_training_command(tmp_path):
    with pytest.raises(FileNotFoundError, match="python -m torch_proxpi.priors.act.train"):
        load_policy(tmp_path)


def test_the_prior_config_points_at_the_factory():
    from pathlib import Path

    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    from torch_proxpi.tasks.nav2d.task import Nav2DTask

    config = OmegaConf.load(Path(__file__).resolve().parents[2] / "conf" / "prior" / "act.yaml")
    with pytest.raises(Exception, match="action_dim=3"):  # hydra wraps the factory's ValueError
        instantiate(config, task=Nav2DTask(), horizon=20)


def test_the_checkpoint_files_are_its_provenance():
    from torch_proxpi.priors.act.prior import checkpoint_files

    names = {path.name for path in checkpoint_files()}
    assert {"config.json", "model.safetensors", TRAINING_RECORD} <= names
