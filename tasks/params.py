"""Turn a config section (a mapping from YAML) into a frozen parameter dataclass, strictly."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields, is_dataclass
from typing import Any, TypeVar

P = TypeVar("P")


def build_params(cls: type[P], values: Mapping[str, Any] | P | None, section: str) -> P:
    """``cls(**values)``; an unknown key is an error naming it (never silently ignored).

    Lists become tuples so that YAML sequences fill tuple-typed fields.
    """
    if values is None:
        return cls()
    if is_dataclass(values) and isinstance(values, cls):
        return values
    if not isinstance(values, Mapping):
        raise ValueError(f"{section}: expected a mapping of {cls.__name__} fields, got {type(values).__name__}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"{section}: unknown keys {unknown}; expected some of {sorted(known)}")
    return cls(**{k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in values.items()})
