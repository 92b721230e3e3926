"""The app: a run from a Hydra config (build, episode runner, statistics, provenance, results), pooling seed
blocks, held-out confirmation, Hydra callbacks and experiments such as fine-tuning. Above the core library,
tasks, priors and hardware; below the report. Entry point: ``python -m torch_proxpi`` (app/cli.py)."""
