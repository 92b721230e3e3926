"""How the report names and orders schemes, tasks, splits and settings (the paper's labels)."""
from __future__ import annotations

SCHEME_ORDER = ["vanilla", "warmstart", "mixture", "mixture_elite", "blend", "gpc_cem", "residual_mppi", "proxpi",
                "proxpi_adaptive"]
SCHEME_LABEL = {"vanilla": "Vanilla MPPI", "warmstart": "Warm-start", "mixture": "Mixture",
                "mixture_elite": "Mixture-Elite", "blend": "Blend", "gpc_cem": "GPC-CEM",
                "residual_mppi": "Residual-MPPI", "proxpi": "ProxPI",
                "proxpi_adaptive": "ProxPI (adaptive α)"}
TASK_LABEL = {"nav2d": "2D navigation", "reach2d": "2D reaching", "fr3_obstacle": "FR3 obstacle",
              "go2_rear": "Go2 rear-up", "g1_squat": "G1 squat", "fr3_switch": "FR3 target switch"}


def scheme_label(scheme: str) -> str:
    return SCHEME_LABEL.get(scheme, scheme)


def scheme_rank(scheme: str) -> int:
    """Position in the paper's column order; schemes it does not know come last."""
    return SCHEME_ORDER.index(scheme) if scheme in SCHEME_ORDER else len(SCHEME_ORDER)


def task_label(task: str) -> str:
    return TASK_LABEL.get(task, task)


def split_label(ood: bool) -> str:
    return "OOD" if ood else "ID"


def value_text(value) -> str:
    """A setting's value as a user would type it on the command line; absent (None) as a dash."""
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def setting_text(setting: tuple[tuple[str, object], ...]) -> str:
    """(("K", 16), ("alpha", 0.5)) -> "K=16, alpha=0.5", the overrides that tell two curves apart."""
    return ", ".join(f"{key}={value_text(value)}" for key, value in setting)
