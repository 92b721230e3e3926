"""``python -m torch_proxpi``: the Hydra entry point; a config error ends in one line naming its reason."""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import InstantiationException
from omegaconf import DictConfig

from torch_proxpi.app.results import RESULTS_NAME
from torch_proxpi.app.run import run


@hydra.main(config_path="pkg://torch_proxpi.conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    """Returns the mean progress, the objective of Hydra's Optuna sweeper."""
    output_dir = Path(HydraConfig.get().runtime.output_dir)
    try:
        if cfg.get("paper") is not None:  # +experiment=paper: a driver of the other experiments
            from torch_proxpi.app.paper import run_paper

            run_paper(cfg)
            return 0.0
        record = run(cfg, output_dir)
    except (ValueError, FileNotFoundError, InstantiationException) as error:
        # A config object that refused its arguments: report its own reason, on one line.
        reason = error.__cause__ if isinstance(error, InstantiationException) and error.__cause__ else error
        sys.exit(f"error: {reason}")
    print(f"{record['task']} ood={record['ood']} {record['scheme']}: progress {record['progress_mean']:.3f} "
          f"+- {record['progress_std']:.3f}, {record['collisions']}/{record['seeds']} collisions, "
          f"{record['wall_s']:.1f} s -> {output_dir / RESULTS_NAME}")
    return record["progress_mean"]
