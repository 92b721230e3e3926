"""The held-out confirmation of a tuning study: its overrides, and seeds that must not overlap."""
import pytest
from omegaconf import OmegaConf

from torch_proxpi.app.heldout import HeldOutConfirmation, confirmation_overrides


def test_the_best_parameters_and_the_heldout_seed_replace_the_studys_own_values():
    overrides = confirmation_overrides(["+experiment=tune", "task=reach2d", "seed=3", "scheme.alpha=0.5"],
                                       {"scheme.alpha": 0.25, "controller.lam": 2.0}, seed=1000)
    assert overrides == ["+experiment=tune", "task=reach2d", "scheme.alpha=0.25", "controller.lam=2.0", "seed=1000"]


def test_heldout_seeds_that_overlap_the_tuning_seeds_are_refused(tmp_path):
    (tmp_path / "optimization_results.yaml").write_text("best_params: {scheme.alpha: 1.0}\nbest_value: 0.9\n")
    config = OmegaConf.create({"seed": 990, "seeds": 50, "hydra": {"sweep": {"dir": str(tmp_path)},
                                                                    "overrides": {"task": []}}})
    with pytest.raises(SystemExit, match="held-out seeds 1000-1049 overlap the tuning seeds 990-1039"):
        HeldOutConfirmation(seed=1000).on_multirun_end(config)


def test_a_confirmation_without_a_study_is_refused(tmp_path):
    config = OmegaConf.create({"seed": 0, "seeds": 5, "hydra": {"sweep": {"dir": str(tmp_path)}}})
    with pytest.raises(SystemExit, match="no optimization_results.yaml"):
        HeldOutConfirmation(seed=1000).on_multirun_end(config)
