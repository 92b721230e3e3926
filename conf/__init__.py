"""Hydra configs, shipped as package data and read with config_path="pkg://torch_proxpi.conf".

Hydra imports this package to read it, so the schema config.yaml names first is registered here, for the
app and for anything that composes the config itself (tests through hydra.compose).
"""
from torch_proxpi.app.schema import register_schema

register_schema()
