"""Hydra callbacks: refuse an output folder that cannot be written before Hydra writes into it."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from omegaconf import DictConfig


def ensure_writable(directory: Path) -> None:
    probe = directory / ".write_probe"
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe.touch()
        probe.unlink()
    except OSError as error:
        # SystemExit, because Hydra turns a callback's exceptions into warnings and carries on.
        raise SystemExit(f"error: output directory {directory} is not writable ({error.strerror})") from None


class WritableOutput(Callback):
    # The folder names interpolate ${hydra:...}, which resolves only once HydraConfig is set;
    # Hydra sets it again, to the same config, when the job starts.
    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        HydraConfig.instance().set_config(config)
        ensure_writable(Path(config.hydra.run.dir))

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        HydraConfig.instance().set_config(config)
        ensure_writable(Path(config.hydra.sweep.dir))
