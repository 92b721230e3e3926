"""Two independent pieces of work at once: one in a worker thread, the other in the calling thread.

The controller uses it to query a prior beside its sample rollout. It pays off where the foreground
releases the GIL for most of its time (``mujoco.rollout``'s C threads, torch kernels, a GPU).
"""
from __future__ import annotations

import threading
from typing import Callable, TypeVar

import torch

A = TypeVar("A")
B = TypeVar("B")


def run_beside(background: Callable[[], A], foreground: Callable[[], B]) -> tuple[A, B]:
    """(background(), foreground()), background in a new thread while foreground runs in this one.

    The worker runs under this thread's autograd mode (grad and inference mode are thread-local in torch).
    Both always finish before this returns, so neither outlives the call; an error of either is raised
    then, the foreground's first.
    """
    grad, inference = torch.is_grad_enabled(), torch.is_inference_mode_enabled()
    outcome: dict[str, object] = {}

    def work() -> None:
        try:
            with torch.inference_mode(inference), torch.set_grad_enabled(grad):
                outcome["value"] = background()
        except BaseException as error:  # handed to the calling thread, raised there
            outcome["error"] = error

    worker = threading.Thread(target=work, name="torch_proxpi-beside", daemon=True)
    worker.start()
    try:
        value = foreground()
    finally:
        worker.join()
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"], value
