"""rsl-rl 5.x checkpoints (written by rsl-rl's own PPO.save, in OnPolicyRunner's layout) as locomotion priors."""
from __future__ import annotations

import pytest
import torch

from torch_proxpi.priors.unitree.policy_files import policy_dir
from torch_proxpi.priors.unitree.rsl_rl_policy import actor_config, load_rsl_rl_actor, rsl_rl_prior
from torch_proxpi.tasks.unitree import GO2, robot_model

rsl_rl = pytest.importorskip("rsl_rl")
from rsl_rl.algorithms import PPO  # noqa: E402
from rsl_rl.models import MLPModel  # noqa: E402
from tensordict import TensorDict  # noqa: E402

torch.set_num_threads(1)
GO2_DEPLOY = policy_dir(GO2.policy_folder) / "deploy.yaml"


def trained_actor(obs_dim=45, actions=12, std_type="scalar", activation="elu", normalization=True):
    torch.manual_seed(0)
    obs = TensorDict({"policy": torch.zeros(4, obs_dim)}, batch_size=[4])
    groups = {"actor": ["policy"], "critic": ["policy"]}
    distribution = None if std_type is None else {"class_name": "GaussianDistribution", "init_std": 0.5,
                                                  "std_type": std_type}
    actor = MLPModel(obs, groups, "actor", actions, hidden_dims=[64, 32], activation=activation,
                     obs_normalization=normalization, distribution_cfg=distribution)
    critic = MLPModel(obs, groups, "critic", 1, hidden_dims=[32])
    if normalization:  # statistics a real run would have gathered
        actor.train()
        actor.update_normalization(TensorDict({"policy": 3.0 + 2.0 * torch.randn(256, obs_dim)}, batch_size=[256]))
    return actor, critic


def save_like_the_runner(path, actor, critic, iteration=10):
    saved = PPO(actor, critic, storage=None).save()  # the dict OnPolicyRunner.save writes, plus iter and infos
    saved["iter"], saved["infos"] = iteration, None
    torch.save(saved, path)
    return path


@pytest.mark.parametrize("std_type", ["scalar", "log", None])  # None: a deterministic actor (a distilled student)
def test_loaded_actor_is_rsl_rls_deterministic_policy(tmp_path, std_type):
    actor, critic = trained_actor(std_type=std_type)
    path = save_like_the_runner(tmp_path / "model_10.pt", actor, critic)
    loaded = load_rsl_rl_actor(path)
    assert (loaded.input_size, loaded.output_size) == (45, 12)
    x = 3.0 + 2.0 * torch.randn(16, 45)
    with torch.no_grad():
        expected = actor.eval()(TensorDict({"policy": x}, batch_size=[16]))
        torch.testing.assert_close(loaded(x), expected, rtol=0, atol=1e-6)


def test_actor_configuration_is_read_off_the_weights(tmp_path):
    actor, _ = trained_actor(std_type="log", normalization=False)
    cfg = actor_config(actor.state_dict())
    assert cfg == {"input_size": 45, "output_dim": 12, "hidden_dims": [64, 32], "activation": "elu",
                   "obs_normalization": False,
                   "distribution_cfg": {"class_name": "GaussianDistribution", "std_type": "log"}}


def test_given_actor_config_is_used(tmp_path):
    actor, critic = trained_actor(activation="tanh")
    path = save_like_the_runner(tmp_path / "model_3.pt", actor, critic)
    cfg = {"class_name": "MLPModel", "hidden_dims": [64, 32], "activation": "tanh", "obs_normalization": True,
           "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 0.5}}
    x = torch.randn(8, 45)
    with torch.no_grad():
        torch.testing.assert_close(load_rsl_rl_actor(path, actor_cfg=cfg)(x),
                                   actor.eval()(TensorDict({"policy": x}, batch_size=[8])), rtol=0, atol=1e-6)
        assert not torch.allclose(load_rsl_rl_actor(path)(x), load_rsl_rl_actor(path, actor_cfg=cfg)(x))


def test_rsl_rl_checkpoint_drives_the_prior_protocol(tmp_path):
    actor, critic = trained_actor()
    prior = rsl_rl_prior(GO2, horizon=6, checkpoint=save_like_the_runner(tmp_path / "model_1.pt", actor, critic),
                         deploy=GO2_DEPLOY)
    prior.reset(2, [0, 1])
    state = torch.tensor(robot_model(GO2).standing_state(), dtype=torch.float32).expand(2, -1)
    U = prior(state)
    assert U.shape == (2, 6, 12) and torch.equal(U[:, 0], U[:, -1])
    U.sum().backward()
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in prior.policy.parameters())


def test_checkpoint_whose_input_does_not_fit_the_observation_is_refused(tmp_path):
    actor, critic = trained_actor(obs_dim=48)
    with pytest.raises(ValueError, match="takes 48 inputs, .* builds an observation of 45"):
        rsl_rl_prior(GO2, 4, save_like_the_runner(tmp_path / "model_1.pt", actor, critic), GO2_DEPLOY)


def test_older_checkpoint_layout_is_named(tmp_path):
    path = tmp_path / "model_0.pt"
    torch.save({"model_state_dict": {"actor.0.weight": torch.zeros(3, 3)}, "iter": 0}, path)
    with pytest.raises(ValueError, match="expected 'actor_state_dict'.*found \\['iter', 'model_state_dict'\\]"):
        load_rsl_rl_actor(path)


def test_weights_that_do_not_fit_the_given_config_are_named(tmp_path):
    actor, critic = trained_actor()
    path = save_like_the_runner(tmp_path / "model_1.pt", actor, critic)
    with pytest.raises(ValueError, match="do not fit the configuration"):
        load_rsl_rl_actor(path, actor_cfg={"hidden_dims": [128], "obs_normalization": True,
                                           "distribution_cfg": {"class_name": "GaussianDistribution"}})

