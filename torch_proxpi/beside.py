"""Two independent pieces of work at once: one in a worker thread, the other in the calling thread.

The controller uses it to query a prior beside its sample rollout. It pays off where the foreground
releases the GIL for most of its time (``mujoco.rollout``'s C threads, torch kernels, a GPU).
"""
from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor, wait
from typing import Callable, TypeVar

import torch

A = TypeVar("A")
B = TypeVar("B")

# One long-lived worker: a replan runs thousands of times per episode, so no thread is started per call.
_WORKER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="torch_proxpi-beside")
_IN_WORKER = threading.local()


def run_beside(background: Callable[[], A], foreground: Callable[[], B]) -> tuple[A, B]:
    """(background(), foreground()), background in the worker thread while foreground runs in this one.

    The worker runs under this thread's autograd mode (grad and inference mode are thread-local in torch).
    Both always finish before this returns, so neither outlives the call; an error of either is raised
    then, the foreground's first.
    """
    if getattr(_IN_WORKER, "active", False):  # a call from inside the worker would wait on itself
        return background(), foreground()
    grad, inference = torch.is_grad_enabled(), torch.is_inference_mode_enabled()

    def work() -> A:
        _IN_WORKER.active = True
        try:
            with torch.inference_mode(inference), torch.set_grad_enabled(grad):
                return background()
        finally:
            _IN_WORKER.active = False

    future = _WORKER.submit(work)
    try:
        value = foreground()
    finally:
        wait([future])
    return future.result(), value
