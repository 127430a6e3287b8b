"""Predicted interactions of a source task, the quantity `minimise = cost` minimises.

A task's predicted cost is a sum of per-parameter terms, κ_p(v) = coef_p · v^power_p (`ParamSpec.cost`), so
it is exact in the MILP (each costed parameter is a one-hot choice) and a curriculum's cost is the sum over
its source tasks. The model is a stated function, not a fit over many runs:
- `agcl/Crafting-v0`: interactions ≈ I₁₂ · (side / 12)³ for a square world, with I₁₂ = 35,000, the median
  interactions DQN needs from scratch at 12×12 over 12 seeds (docs/benchmarks/runtime.md: 34,720 and 36,048
  are the middle two). The same law predicts 162k at 20×20, where seed 0 from scratch took about 160k; the
  sources of the pogo-stick graph curriculum (1–3 objects, 7×7 to 9×9 worlds) took 2.1k–4.5k each, the cube
  law says 7.0k–14.8k, so it overstates tasks with few objects: counts are not in the model (no measurement
  separates them), only the world. Written separably, κ(width) + κ(height) with κ(s) = ½ I₁₂ (s / 12)³: equal
  to the law on square worlds, never below it on others (AM–GM).
- any other environment (the catalogue, `agcl_dsl.environments`, says which have a `cost_model`): no cost
  model (every coefficient 0); `minimise = cost` is then refused (E105).
The target's own cost is the same for every curriculum, so it is not in the objective; how much a source helps
the target is what the η bound on the mean jump keeps.
"""

from __future__ import annotations

from collections.abc import Sequence

from agcl_dsl.environments import has_cost_model
from agcl_dsl.model import Model
from solver.instance import Config, ParamSpec

SCRATCH_AT_12 = 35_000.0  # median interactions from scratch at 12×12 (docs/benchmarks/runtime.md, 12 seeds)
SIDE_POWER = 3.0


def cost_terms(model: Model) -> dict[str, tuple[float, float]]:
    """Per parameter (coef, power) of its cost term; (0, 1) where the model has none."""
    crafting = has_cost_model(model.environment.id)
    coef = 0.5 * SCRATCH_AT_12 / 12.0**SIDE_POWER
    return {
        ref: ((coef, SIDE_POWER) if crafting and c.name == "world_size" else (0.0, 1.0))
        for ref, _, c in model.params()
    }


def term(p: ParamSpec, v: float) -> float:
    coef, power = p.cost
    return coef * v**power if coef else 0.0


def task_cost(params: Sequence[ParamSpec], config: Config) -> float:
    """Predicted interactions of the task with initial state `config`."""
    return sum(term(p, v) for p, v in zip(params, config, strict=True))


def has_cost(params: Sequence[ParamSpec]) -> bool:
    return any(p.cost[0] for p in params)
