"""Batched MPPI whose prior enters through a pluggable scheme.

Shapes: B independent problems x K samples x T steps x nu action dims. B = 1 is not special.
"""
from __future__ import annotations

from typing import Callable, Optional, Sequence, Union

import torch
from torch import Tensor, nn

from torch_proxpi.beside import run_beside
from torch_proxpi.noise import Generators, make_noise
from torch_proxpi.prior_plan import PriorPlan, PriorQuery
from torch_proxpi.schemes import Scheme, Vanilla
from torch_proxpi.shift import shift_nominal
from torch_proxpi.validation import check_positive, check_tensor
from torch_proxpi.weights import effective_sample_size

CostFn = Callable[[Tensor], Tensor]  # V [B, K, T, nu] -> S [B, K]
RolloutCost = Callable[[Tensor, Tensor], Tensor]  # (state [B, ...], V [B, K, T, nu]) -> S [B, K]
Prior = Union[None, Tensor, PriorPlan, PriorQuery]


class MPPI(nn.Module):
    """Model predictive path integral control with a prior-injection scheme.

    ``improve`` is one update of a given nominal (stateless). ``forward`` is closed loop:
    it keeps its own nominal per problem, improves it on ``rollout_cost``, returns the
    first action and shifts the horizon.

    Invalid samples: samples whose objective is NaN or inf get zero weight; if no sample of a
    problem is valid, that problem keeps its nominal and ``info["all_invalid"]`` flags it (and
    gradients through that problem's update are zero, never NaN).

    noise: "gaussian" (i.i.d. per step), "single_instance" (one perturbation per sample) or
    "spline" (``noise_knots`` knots, default 4, linearly interpolated over the horizon; sigma is
    the std of each knot, see ``torch_proxpi.noise.SplineNoise``).
    dtype: of the buffers (sigma, bounds, nominal); None follows ``torch.get_default_dtype()``.
    ``.to(dtype)`` / ``.double()`` convert the controller and its scheme's state afterwards.
    compile: ``torch.compile`` the update around the cost (proposal and clamp; objective, weights,
    weighted mean and ESS). The noise is drawn eagerly, from the same generators, so a compiled
    controller draws the same samples as an eager one and agrees with it to float rounding. The
    first update of each batch shape pays the compilation (seconds on a CPU, a C++ compiler needed).
    """

    def __init__(
        self,
        horizon: int,
        action_dim: int,
        num_samples: int,
        sigma: Union[float, Sequence[float], Tensor],
        temperature: float,
        scheme: Optional[Scheme] = None,
        noise: str = "gaussian",
        action_low: Union[None, float, Sequence[float], Tensor] = None,
        action_high: Union[None, float, Sequence[float], Tensor] = None,
        rollout_cost: Optional[RolloutCost] = None,
        dtype: Optional[torch.dtype] = None,
        noise_knots: Optional[int] = None,
        compile: bool = False,
    ):
        super().__init__()
        for name, value in (("horizon", horizon), ("action_dim", action_dim), ("num_samples", num_samples)):
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        dtype = torch.get_default_dtype() if dtype is None else dtype
        if not isinstance(dtype, torch.dtype) or not dtype.is_floating_point:
            raise ValueError(f"dtype must be a floating-point torch.dtype, got {dtype}")
        self.horizon, self.action_dim, self.num_samples = horizon, action_dim, num_samples
        self.temperature = check_positive("temperature", temperature)
        self.scheme = scheme if scheme is not None else Vanilla()
        self.noise = make_noise(noise, horizon, noise_knots)
        self.rollout_cost = rollout_cost
        self.compiled = bool(compile)
        # Plain functions, not bound methods: torch.compile then guards on their arguments only.
        self._propose = torch.compile(propose_samples) if self.compiled else propose_samples
        self._finish = torch.compile(finish_update) if self.compiled else finish_update

        self.register_buffer("sigma", self._per_dim("sigma", sigma, dtype))
        if not torch.all(self.sigma > 0):
            raise ValueError(f"sigma must be > 0 in every dimension, got {self.sigma.tolist()}")
        low = None if action_low is None else self._per_dim("action_low", action_low, dtype)
        high = None if action_high is None else self._per_dim("action_high", action_high, dtype)
        if low is not None and high is not None and not torch.all(low < high):
            raise ValueError(f"action_low must be < action_high, got {low.tolist()} and {high.tolist()}")
        self.register_buffer("action_low", low)
        self.register_buffer("action_high", high)
        self.register_buffer("nominal", None)
        self.generators: Generators = None

    def _per_dim(self, name: str, value, dtype: torch.dtype) -> Tensor:
        tensor = torch.as_tensor(value, dtype=dtype).flatten()
        if tensor.numel() == 1:
            tensor = tensor.expand(self.action_dim).clone()
        if tensor.shape != (self.action_dim,):
            raise ValueError(f"{name} must be a float or have {self.action_dim} entries (action_dim), got shape {tuple(tensor.shape)}")
        return tensor

    # ------------------------------------------------------------------ one update
    def improve(self, cost_fn: CostFn, nominal: Tensor, prior: Prior = None,
                generator: Generators = None) -> tuple[Tensor, dict]:
        """One MPPI update of ``nominal [B, T, nu]``.

        prior: U_p [B, T, nu] or a PriorPlan (Residual-MPPI needs its log_prob); ignored by Vanilla. Or a
            PriorQuery, the prior not yet queried: where the scheme reads the prior only after the cost
            (``Scheme.proposal_reads_prior`` False: ProxPI), the query runs in a worker thread beside
            ``cost_fn``, else before the samples are drawn; the result is the same either way. The two
            must then be safe to run at once (a prior that rolls out on the same planning model is not).
        generator: one torch.Generator for the batch, or one per problem (B of them).
        Returns U_next [B, T, nu] and info with "ess" [B], "weights" [B, K], "costs" [B, K]
        (task cost), "objective" [B, K] (the scheme's S'), "samples" V, "all_invalid" [B], "prior" (the
        PriorPlan the update used, None without one).
        """
        batch = self._check_nominal(nominal)
        query = prior if isinstance(prior, PriorQuery) else None
        if query is not None and self.scheme.proposal_reads_prior:
            query, prior = None, prior()
        plan = None if query is not None else self._check_prior(prior, batch)
        noise = self.noise.sample(batch, self.num_samples, self.horizon, self.action_dim,
                                  generator, self.sigma.dtype, self.sigma.device)
        samples = self._propose(self.scheme, nominal, plan, noise, self.sigma, self.action_low, self.action_high)
        if query is None:
            costs = cost_fn(samples)
        else:
            answer, costs = run_beside(query, lambda: cost_fn(samples))
            plan = self._check_prior(answer, batch)
        if not isinstance(costs, Tensor) or tuple(costs.shape) != (batch, self.num_samples):
            got = tuple(costs.shape) if isinstance(costs, Tensor) else type(costs).__name__
            raise ValueError(f"cost_fn returned {got}, expected a tensor of shape {(batch, self.num_samples)}")
        improved, info = self._finish(self.scheme, nominal, plan, samples, costs, self.temperature)
        info["costs"], info["samples"], info["prior"] = costs, samples, plan
        return improved, info

    # ------------------------------------------------------------------ closed loop
    def reset(self, batch_size: int, seeds: Optional[Sequence[int]] = None,
              nominal: Optional[Tensor] = None) -> None:
        """Start B episodes: zero (or given) nominal, one generator per problem from ``seeds``."""
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size}")
        if nominal is None:
            nominal = self._clamp(torch.zeros(batch_size, self.horizon, self.action_dim,
                                              dtype=self.sigma.dtype, device=self.sigma.device))
        self._check_nominal(nominal, batch_size)
        self.nominal = nominal.detach().clone()
        if seeds is not None:
            if len(seeds) != batch_size:
                raise ValueError(f"got {len(seeds)} seeds for batch_size {batch_size}; expected one per problem")
            self.generators = [torch.Generator(device=self.sigma.device).manual_seed(int(s)) for s in seeds]
        self.scheme.reset()

    def forward(self, state: Tensor, prior: Prior = None) -> tuple[Tensor, dict]:
        """Improve the carried nominal from ``state``, return the first action [B, nu], shift."""
        if self.rollout_cost is None:
            raise ValueError("forward needs rollout_cost=(state, V) -> S at construction; use improve() otherwise")
        if self.nominal is None:
            raise ValueError("call reset(batch_size, seeds) before the first closed-loop step")
        improved, info = self.improve(lambda samples: self.rollout_cost(state, samples),
                                      self.nominal, prior, self.generators)
        info["nominal"] = improved
        # The carried nominal is detached so that an episode does not grow one autograd graph.
        self.nominal = shift_nominal(improved.detach())
        return improved[:, 0], info

    # ------------------------------------------------------------------ checks
    def _clamp(self, actions: Tensor) -> Tensor:
        return clamp_actions(actions, self.action_low, self.action_high)

    def _check_nominal(self, nominal: Tensor, batch: Optional[int] = None) -> int:
        check_tensor("nominal", nominal, (batch, self.horizon, self.action_dim), self.sigma.dtype, self.sigma.device)
        if not torch.isfinite(nominal).all():
            raise ValueError("nominal contains NaN or inf")
        return nominal.shape[0]

    def _check_prior(self, prior: Prior, batch: int) -> Optional[PriorPlan]:
        if prior is None:
            if self.scheme.uses_prior:
                raise ValueError(f"{type(self.scheme).__name__} injects a prior: pass prior=U_p of shape "
                                 f"[{batch}, {self.horizon}, {self.action_dim}]")
            return None
        plan = prior if isinstance(prior, PriorPlan) else PriorPlan(prior)
        check_tensor("prior", plan.actions, (batch, self.horizon, self.action_dim), self.sigma.dtype, self.sigma.device)
        if self.scheme.needs_log_prob and plan.log_prob is None:
            raise ValueError(f"{type(self.scheme).__name__} needs the prior's likelihood: pass prior=PriorPlan(actions, log_prob)")
        return plan

    def extra_repr(self) -> str:
        return (f"horizon={self.horizon}, action_dim={self.action_dim}, num_samples={self.num_samples}, "
                f"temperature={self.temperature}, noise={type(self.noise).__name__}"
                + (", compiled" if self.compiled else ""))


# The two halves of an update around the cost, as functions of tensors and the scheme, so that
# ``MPPI(compile=True)`` can hand each to torch.compile whole.
def clamp_actions(actions: Tensor, low: Optional[Tensor], high: Optional[Tensor]) -> Tensor:
    if low is None and high is None:
        return actions
    return torch.clamp(actions, low, high)


def propose_samples(scheme: Scheme, nominal: Tensor, plan: Optional[PriorPlan], noise: Tensor, sigma: Tensor,
                    low: Optional[Tensor], high: Optional[Tensor]) -> Tensor:
    """The scheme's samples V [B, K, T, nu] from standard-normal noise, within the action bounds."""
    return clamp_actions(scheme.propose(nominal, plan, noise, sigma), low, high)


def finish_update(scheme: Scheme, nominal: Tensor, plan: Optional[PriorPlan], samples: Tensor, costs: Tensor,
                  temperature: float) -> tuple[Tensor, dict]:
    """Costs [B, K] -> (U_next [B, T, nu], info): objective, weights, weighted mean, ESS.

    A problem with no valid sample keeps its nominal."""
    objective = scheme.objective(costs, samples, plan)
    update = scheme.update(nominal, samples, objective, temperature)
    if update.objective is not None:  # the update completed S' itself (a weight that depends on lambda)
        objective = update.objective
    improved = torch.where(update.all_invalid[:, None, None], nominal, update.nominal)
    return improved, {"ess": effective_sample_size(update.weights), "weights": update.weights,
                      "objective": objective, "all_invalid": update.all_invalid}
