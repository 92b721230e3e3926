"""Hydra configs, shipped as package data and read with config_path="pkg://torch_proxpi.conf"."""
