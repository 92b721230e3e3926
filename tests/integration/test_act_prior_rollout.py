"""The committed ACT prior alone on the MuJoCo FR3: it reaches the training target whatever is commanded."""
import numpy as np
import pytest
import torch

pytest.importorskip("lerobot")
pytest.importorskip("mujoco_menagerie")

from torch_proxpi.priors.act.evaluate import commanded_scene, run_prior_alone  # noqa: E402
from torch_proxpi.priors.act.prior import ActPrior, load_policy  # noqa: E402
from torch_proxpi.tasks.fr3 import target_reach  # noqa: E402

pytestmark = pytest.mark.integration
SEEDS = [0, 1, 2, 3]


@pytest.fixture
def one_thread():
    """A batch of 4 is slower on two threads of a shared 2-core machine than on one."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def test_prior_alone_reaches_the_training_target_and_ignores_the_commanded_one(one_thread):
    prior = ActPrior(load_policy(), horizon=20)
    trained = run_prior_alone(prior, SEEDS, duration=4.0, scene=commanded_scene(target_reach.TARGET_POS, len(SEEDS)))
    assert trained["pos_error"][:, 0].min() > 0.05  # the starts are away from the target
    assert trained["pos_error"][:, -1].max() < 0.01
    assert np.degrees(trained["rot_error"][:, -1]).max() < 3.0
    assert not trained["contact"].any()
    distance_to_switch_target = np.linalg.norm(trained["ee_pos"][:, -1] - target_reach.SWITCH_TARGET_POS, axis=-1)
    assert distance_to_switch_target.min() > 0.3
    # Commanding the switch target changes nothing: the prior never reads the scene.
    switched = run_prior_alone(prior, SEEDS, duration=1.0,
                               scene=commanded_scene(target_reach.SWITCH_TARGET_POS, len(SEEDS)))
    np.testing.assert_array_equal(switched["ee_pos"], trained["ee_pos"][:, : switched["ee_pos"].shape[1]])
