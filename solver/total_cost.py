"""The predicted total cost of a curriculum: a small log-linear model, fitted to measured runs, of the
interactions each source task spends, of the target's after transfer and of the target trained alone, each
a log-normal.

Form (natural logs of interactions; `agcl/Crafting-v0` only; side = √(width·height), objects = Σ `<class>.env`
of the task's initial state, distractors included; steps = the fewest DFA transitions from the initial node
to the task's goal node, self-loops left out: how many events the task must fire in order, 4 for the
pogo-stick recipe, 7 for the ordered chain):
- a source task:               log I = a_s + b_s·log(side/12) + c_s·objects + d_s·inherits + e_s·(steps − 4)
  (inherits = 1 when the task has in-edges, so starts from Σβ·Q; its cost is the interactions it *spent*:
  the runtime stops a source at its threshold, on a plateau or at its budget, and every one is paid);
- the target alone (scratch):  log I₀ = a₀ + b₀·log(side/12) + c₀·objects + e₀·(steps − 4);
- the target after transfer:   log I_T = log I₀(target) + t₀ + t_na·not_accepting + t_J·jump + t_s·(steps − 4)
  (not_accepting = the β share of its in-edges from sources at no accepting DFA node, jump = Σβ·J of its
  in-edges: what it inherits; t₀ is the log ratio to scratch after an accepting-node source);
- a target-only baseline m (GSRS, QRM, ...): log I_m = log I₀(target) + δ_m + δ_s,m·(steps − 4).
Each part is fitted by penalised least squares on log interactions: the intercepts are free, every other
coefficient has a Gaussian prior (`PRIORS`: the side exponent the cube law of `solver/cost.py`, 3 ± 1; the
others 0, "no effect", ± their sd), so a coefficient the data cannot identify stays at its prior and its
posterior sd says so. The residual sd σ is re-estimated with the fit (σ² = RSS / (n − trace of the hat
matrix)). A prediction is the log-normal (μ, √(σ² + xᵀΣx)), Σ the coefficients' posterior covariance (the
scratch part's added where the target after transfer or a baseline is offset by it). A curriculum's total,
Σ sources + target after transfer, is the log-normal of the same mean and variance (Fenton–Wilkinson, the
tasks taken as independent). A target that never reached its threshold (a censored run) is entered as
censored at what it spent: the parts of the target are fitted by maximum a posteriori of the censored
normal likelihood (Tobit: a censored record contributes log P(log I > log spent)), their covariance the
inverse Hessian there (Laplace); a part with no censored record is the closed-form least squares above.
So a task whose scratch runs all fail still says "more than this". A source's record is its spent
interactions, reached or not.

`with_predictions` writes each source's median into plan.json when the training options read it (the learner
options `budget_by_prediction`, `plateau_min_predicted`), and only then. This module knows nothing of files of
runs (`solver.calibrate` reads them) and never imports the runtime.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from agcl_dsl.diagnostics import UserError
from agcl_dsl.environments import ENVIRONMENTS, has_cost_model

MODEL_VERSION = "agcl-cost-model/2"
# the environment a model is fitted for: the one the catalogue (`agcl_dsl.environments`) gives a cost model
(CRAFTING_ID,) = (e.id for e in ENVIRONMENTS.values() if e.cost_model)
REF_SIDE = 12.0  # log(side / 12): the intercepts are a 12×12 world's ...
REF_STEPS = 4  # ... and a task of 4 steps (the pogo-stick recipe's): the feature is steps − 4
SHIPPED = "cost_model.json"  # in solver/data/
DIGITS = 12  # the model file's floats are rounded to this many decimals (stable bytes)
ASSUMED_SD = 1.0  # the residual sd when the records leave no degree of freedom (stated in the file)

# (prior mean, prior sd) of each coefficient; None: free (the intercepts)
PRIORS: dict[str, tuple[float, float] | None] = {
    "intercept": None,
    "log_side": (3.0, 1.0),
    "objects": (0.0, 0.5),
    "inherits": (0.0, 1.0),
    "not_accepting": (0.0, 1.0),
    "jump": (0.0, 1.0),
    "steps": (0.0, 1.0),
}
FEATURES: dict[str, tuple[str, ...]] = {
    "source": ("intercept", "log_side", "objects", "inherits", "steps"),
    "scratch": ("intercept", "log_side", "objects", "steps"),
    "transfer": ("intercept", "not_accepting", "jump", "steps"),
    "method": ("intercept", "steps"),
}
OFFSET_BY_SCRATCH = ("transfer", "method")  # parts fitted as log ratios to the scratch prediction


class CostModelError(UserError):
    """A cost-model file that cannot be read, is not JSON or has another version or form."""

    default_code = "E109"


# ---- what the model reads of a plan ---------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ShapeVertex:
    id: str
    initial: Mapping[str, float]
    dfa_node: int
    is_target: bool


@dataclass(frozen=True, slots=True)
class ShapeEdge:
    src: str
    dst: str
    jump: float
    beta: float


@dataclass(frozen=True, slots=True)
class Shape:
    """A curriculum as the model sees it: its environment, tasks, edges, the DFA's accepting nodes, and
    each DFA node's steps from the initial node (`dfa_steps`)."""

    env: str
    vertices: tuple[ShapeVertex, ...]
    edges: tuple[ShapeEdge, ...]
    accepting: frozenset[int]
    steps: Mapping[int, int]

    @classmethod
    def of_plan(cls, plan: Any) -> Shape:
        """From an `agcl_dsl.plan.Plan`."""
        cur = plan.curriculum
        return cls(
            plan.environment.id,
            tuple(ShapeVertex(v.id, dict(v.initial), v.dfa_node, v.is_target) for v in cur.vertices),
            tuple(ShapeEdge(e.src, e.dst, e.jump, e.beta) for e in cur.edges),
            frozenset(plan.dfa.accepting),
            dfa_steps(plan.dfa.initial, ((e.src, e.dst) for e in plan.dfa.edges)),
        )

    @classmethod
    def of_json(cls, doc: Mapping[str, Any]) -> Shape:
        """From plan.json's data (KeyError / TypeError / ValueError when it is not of that form)."""
        cur = doc["curriculum"]
        return cls(
            str(doc["environment"]["id"]),
            tuple(
                ShapeVertex(
                    str(v["id"]),
                    {str(k): float(x) for k, x in v["initial"].items()},
                    int(v["dfa_node"]),
                    bool(v["is_target"]),
                )
                for v in cur["vertices"]
            ),
            tuple(
                ShapeEdge(str(e["src"]), str(e["dst"]), float(e["jump"]), float(e["beta"]))
                for e in cur["edges"]
            ),
            frozenset(int(n) for n in doc["dfa"]["accepting"]),
            dfa_steps(
                int(doc["dfa"]["initial"]), ((int(e["src"]), int(e["dst"])) for e in doc["dfa"]["edges"])
            ),
        )

    @property
    def target(self) -> ShapeVertex:
        return next(v for v in self.vertices if v.is_target)

    @property
    def sources(self) -> tuple[ShapeVertex, ...]:
        return tuple(v for v in self.vertices if not v.is_target)

    def vertex(self, vid: str) -> ShapeVertex:
        return next(v for v in self.vertices if v.id == vid)

    def in_edges(self, vid: str) -> tuple[ShapeEdge, ...]:
        return tuple(e for e in self.edges if e.dst == vid)


def dfa_steps(initial: int, edges: Iterable[tuple[int, int]]) -> dict[int, int]:
    """The fewest DFA transitions from `initial` to each node it reaches, self-loops left out."""
    import networkx as nx

    g = nx.DiGraph((s, d) for s, d in edges if s != d)
    g.add_node(initial)
    return {int(n): int(k) for n, k in nx.single_source_shortest_path_length(g, initial).items()}


def task_steps(shape: Shape, vid: str) -> float:
    """A task's steps to its goal node (the target: to the nearest accepting node), less `REF_STEPS`."""
    v = shape.vertex(vid)
    goals = shape.accepting if v.is_target else frozenset((v.dfa_node,))
    return float(min((shape.steps[g] for g in goals if g in shape.steps), default=REF_STEPS) - REF_STEPS)


def has_features(shape: Shape) -> bool:
    """Whether the model can describe the plan's tasks: the crafting env, every task with a world size."""
    keys = ("world_size.width", "world_size.height")
    return has_cost_model(shape.env) and all(k in v.initial for v in shape.vertices for k in keys)


def _world(initial: Mapping[str, float]) -> tuple[float, float]:
    """log(side / 12) and the object count of a crafting task's initial state."""
    side = math.sqrt(initial["world_size.width"] * initial["world_size.height"])
    objects = sum(max(0.0, float(round(x))) for k, x in initial.items() if k.endswith(".env"))
    return math.log(side / REF_SIDE), objects


def source_x(shape: Shape, vid: str) -> dict[str, float]:
    log_side, objects = _world(shape.vertex(vid).initial)
    inherits = 1.0 if shape.in_edges(vid) else 0.0
    steps = task_steps(shape, vid)
    return {"intercept": 1.0, "log_side": log_side, "objects": objects, "inherits": inherits, "steps": steps}


def scratch_x(shape: Shape) -> dict[str, float]:
    log_side, objects = _world(shape.target.initial)
    return {
        "intercept": 1.0,
        "log_side": log_side,
        "objects": objects,
        "steps": task_steps(shape, shape.target.id),
    }


def method_x(shape: Shape) -> dict[str, float]:
    return {"intercept": 1.0, "steps": task_steps(shape, shape.target.id)}


def transfer_x(shape: Shape) -> dict[str, float]:
    ins = shape.in_edges(shape.target.id)
    other = sum(e.beta for e in ins if shape.vertex(e.src).dfa_node not in shape.accepting)
    jump = sum(e.beta * e.jump for e in ins)
    return {
        "intercept": 1.0,
        "not_accepting": other,
        "jump": jump,
        "steps": task_steps(shape, shape.target.id),
    }


# ---- the model ------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class LogNormal:
    """A prediction: log I ~ N(mu, sd²)."""

    mu: float
    sd: float

    @property
    def median(self) -> float:
        return math.exp(self.mu)

    @property
    def low(self) -> float:  # the 16th percentile: median / e^sd
        return math.exp(self.mu - self.sd)

    @property
    def high(self) -> float:  # the 84th percentile
        return math.exp(self.mu + self.sd)

    @property
    def mean(self) -> float:
        return math.exp(self.mu + self.sd**2 / 2)


def lognormal_sum(parts: Sequence[LogNormal]) -> LogNormal:
    """Fenton–Wilkinson: the log-normal with the mean and variance of a sum of independent log-normals."""
    mean = sum(p.mean for p in parts)
    var = sum((math.exp(p.sd**2) - 1.0) * math.exp(2 * p.mu + p.sd**2) for p in parts)
    s2 = math.log1p(var / mean**2)
    return LogNormal(math.log(mean) - s2 / 2, math.sqrt(s2))


@dataclass(frozen=True, slots=True)
class Part:
    """One fitted part: coefficients over `features`, their posterior covariance, the residual sd."""

    features: tuple[str, ...]
    coef: tuple[float, ...]
    cov: tuple[tuple[float, ...], ...]
    sd: float
    records: int
    dof: float  # n − trace of the hat matrix
    censored: int = (
        0  # targets that never reached their threshold, entered as censored at what they spent ...
    )
    unreached: int = 0  # ... or sources that stopped without their threshold, kept at what they spent
    sd_assumed: bool = False  # no degree of freedom left: sd is ASSUMED_SD

    def mean(self, x: Mapping[str, float]) -> float:
        return sum(c * x[f] for c, f in zip(self.coef, self.features, strict=True))

    def param_var(self, x: Mapping[str, float]) -> float:
        v = [x[f] for f in self.features]
        return max(0.0, sum(v[i] * self.cov[i][j] * v[j] for i in range(len(v)) for j in range(len(v))))

    def posterior_sd(self, name: str) -> float:
        i = self.features.index(name)
        return math.sqrt(max(0.0, self.cov[i][i]))


@dataclass(frozen=True, slots=True)
class CostModel:
    environment: str
    parts: Mapping[str, Part]  # "source", "scratch", "transfer"
    methods: Mapping[str, Part]  # target-only baselines, by method name
    fit: Mapping[str, Any] = field(default_factory=dict)  # what it was fitted on, and how well

    def alone(self, shape: Shape) -> LogNormal | None:
        p = self.parts.get("scratch")
        if p is None:
            return None
        x = scratch_x(shape)
        return LogNormal(p.mean(x), math.sqrt(p.sd**2 + p.param_var(x)))

    def _offset(self, part: Part, x: Mapping[str, float], shape: Shape) -> LogNormal:
        s = self.parts["scratch"]
        x0 = scratch_x(shape)
        mu = s.mean(x0) + part.mean(x)
        return LogNormal(mu, math.sqrt(part.sd**2 + part.param_var(x) + s.param_var(x0)))

    def source(self, shape: Shape, vid: str) -> LogNormal | None:
        p = self.parts.get("source")
        if p is None:
            return None
        x = source_x(shape, vid)
        return LogNormal(p.mean(x), math.sqrt(p.sd**2 + p.param_var(x)))

    def after_transfer(self, shape: Shape) -> LogNormal | None:
        p = self.parts.get("transfer")
        if p is None or "scratch" not in self.parts:
            return None
        return self._offset(p, transfer_x(shape), shape)

    def method(self, name: str, shape: Shape) -> LogNormal | None:
        p = self.methods.get(name)
        if p is None or "scratch" not in self.parts:
            return None
        return self._offset(p, method_x(shape), shape)

    def predict(self, shape: Shape) -> Prediction | None:
        """The curriculum's predictions, or None when the model cannot make them (another environment, or a
        part it was not fitted for)."""
        if shape.env != self.environment or not has_features(shape):
            return None
        alone = self.alone(shape)
        if alone is None:
            return None
        sources = tuple((v.id, self.source(shape, v.id)) for v in shape.sources)
        if not sources:  # the target alone: nothing is transferred
            target: LogNormal | None = alone
        else:
            target = self.after_transfer(shape)
        if target is None or any(p is None for _, p in sources):
            return None
        tasks = tuple((vid, p) for vid, p in sources if p is not None)
        total = lognormal_sum([p for _, p in tasks] + [target])
        src_sum = lognormal_sum([p for _, p in tasks]) if tasks else None
        methods = tuple((m, p) for m in sorted(self.methods) if (p := self.method(m, shape)) is not None)
        return Prediction(tasks, src_sum, target, total, alone, methods)


@dataclass(frozen=True, slots=True)
class Prediction:
    tasks: tuple[tuple[str, LogNormal], ...]  # each source task, in the plan's order
    sources: LogNormal | None  # their sum (None: no sources)
    target: LogNormal  # the target after transfer
    total: LogNormal  # sources + target after transfer
    alone: LogNormal  # the target alone, from scratch
    methods: tuple[tuple[str, LogNormal], ...]  # target-only baselines (GSRS, ...)

    @property
    def shaped_alone(self) -> LogNormal | None:
        """The target alone with DFA shaping: the fitted `SHAPING_METHOD` baseline, when the model has it."""
        return dict(self.methods).get(SHAPING_METHOD)

    @property
    def best_alone(self) -> tuple[str, LogNormal]:
        """The cheaper (by median) of the target alone without and with DFA shaping: ("scratch" | "shaping",
        its prediction)."""
        s = self.shaped_alone
        if s is not None and s.median < self.alone.median:
            return "shaping", s
        return "scratch", self.alone

    @property
    def costs_more(self) -> bool:
        """The verdict: the curriculum's predicted total (median) is not below the target alone's, with or
        without DFA shaping."""
        return bool(self.tasks) and self.total.median >= self.best_alone[1].median


SHAPING_METHOD = "gsrs"  # the target-only baseline that is the target alone with DFA shaping (GSRS)
PREDICTION_OPTIONS = ("budget_by_prediction", "plateau_min_predicted")  # learner options that read them


def uses_predictions(options: Mapping[str, Any]) -> bool:
    """Whether training options read the sources' predictions (`budget_by_prediction`, a positive
    `plateau_min_predicted`): only then does plan.json carry them."""
    return options.get("budget_by_prediction") is True or float(options.get("plateau_min_predicted", 0)) > 0


def with_predictions(plan: Any, prediction: Prediction | None) -> Any:
    """The `agcl_dsl.plan.Plan` with each source vertex's `predicted_interactions` (the median, rounded) when
    its training options use them (`uses_predictions`) and the model made a prediction; else `plan`."""
    if prediction is None or not uses_predictions(dict(plan.training.options)):
        return plan
    import dataclasses

    medians = {vid: max(1, round(p.median)) for vid, p in prediction.tasks}
    cur = plan.curriculum
    vertices = tuple(
        dataclasses.replace(v, predicted_interactions=medians[v.id]) if v.id in medians else v
        for v in cur.vertices
    )
    return dataclasses.replace(plan, curriculum=dataclasses.replace(cur, vertices=vertices))


# ---- fitting --------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Record:
    """One measured task: which part it informs, its features, its interactions and whether it reached its
    threshold; `target_x` (the target's scratch features) for the parts offset by the scratch prediction."""

    part: str  # "source", "scratch", "transfer" or "method"
    x: Mapping[str, float]
    interactions: int
    reached: bool
    task: str
    method: str
    target_x: Mapping[str, float] | None = None


def _solve(a: list[list[float]], b: list[float]) -> list[float]:
    import numpy as np

    return [float(v) for v in np.linalg.solve(np.array(a), np.array(b))]


def fit_part(
    features: Sequence[str],
    xs: Sequence[Mapping[str, float]],
    ys: Sequence[float],
    offsets: Sequence[float],
    censored: Sequence[bool] | None = None,
) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...], float, float, bool]:
    """The fit of ys − offsets on the features with `PRIORS`: (coef, covariance, sd, dof, whether sd was
    assumed). Without censored records, penalised least squares, σ and the fit iterated to a fixed point
    (the prior's weight depends on σ); with them (`censored[i]`: ys[i] is a lower bound), `_censored_fit`."""
    import numpy as np

    X = np.array([[x[f] for f in features] for x in xs], dtype=float)
    y = np.array(ys, dtype=float) - np.array(offsets, dtype=float)
    n, k = X.shape
    prec = np.array([0.0 if PRIORS[f] is None else 1.0 / PRIORS[f][1] ** 2 for f in features])
    m = np.array([0.0 if PRIORS[f] is None else PRIORS[f][0] for f in features])
    cens = np.array(censored if censored is not None else [False] * n, dtype=bool)
    if cens.any():
        return _censored_fit(X, y, cens, prec, m)
    sd, assumed = ASSUMED_SD, False
    theta = m
    cov = np.eye(k)
    for _ in range(200):
        A = X.T @ X / sd**2 + np.diag(prec)
        cov = np.linalg.inv(A)
        theta = cov @ (X.T @ y / sd**2 + prec * m)
        r = y - X @ theta
        dof = n - float(np.trace(cov @ X.T @ X)) / sd**2
        if dof < 1.0:
            sd_new, assumed = ASSUMED_SD, True
        else:
            sd_new, assumed = math.sqrt(max(float(r @ r) / dof, 1e-12)), False
        if abs(sd_new - sd) < 1e-12:
            break
        sd = sd_new
    A = X.T @ X / sd**2 + np.diag(prec)
    cov = np.linalg.inv(A)
    theta = cov @ (X.T @ y / sd**2 + prec * m)
    dof = n - float(np.trace(cov @ X.T @ X)) / sd**2
    return _fit_tuple(theta, cov, sd, dof, assumed)


def _fit_tuple(theta: Any, cov: Any, sd: float, dof: float, assumed: bool) -> Any:
    return (
        tuple(float(v) for v in theta),
        tuple(tuple(float(v) for v in row) for row in cov),
        float(sd),
        float(dof),
        assumed,
    )


def _censored_fit(X: Any, y: Any, cens: Any, prec: Any, m: Any) -> Any:
    """The maximum a posteriori of the censored normal (Tobit) likelihood with the Gaussian priors: an
    observed record contributes log φ((y − xθ)/σ) − log σ, a censored one log Φ(−(y − xθ)/σ), the chance
    that the record lies above its bound; σ is fitted with θ (log σ, flat prior) while the observed records
    leave a degree of freedom, else held at `ASSUMED_SD`. The covariance is the inverse Hessian in θ at the
    optimum (σ held), the observed records weighing 1/σ² and each censored one λ(λ − z)/σ², λ the inverse
    Mills ratio at its z; dof = n − the trace of that hat matrix."""
    import numpy as np
    from scipy.optimize import minimize
    from scipy.special import log_ndtr

    n, k = X.shape
    obs = ~cens
    n_obs = int(obs.sum())
    assumed = n_obs - k < 1

    def split(v: Any) -> tuple[Any, float]:
        return v[:k], (math.log(ASSUMED_SD) if assumed else float(v[k]))

    def objective(v: Any) -> tuple[float, Any]:
        theta, s = split(v)
        sd = math.exp(s)
        mu = X @ theta
        r = (y[obs] - mu[obs]) / sd
        z = (y[cens] - mu[cens]) / sd
        logsf = log_ndtr(-z)
        lam = np.exp(-0.5 * z**2 - 0.5 * math.log(2 * math.pi) - logsf)
        f = 0.5 * float(r @ r) + n_obs * s - float(logsf.sum()) + 0.5 * float(prec @ (theta - m) ** 2)
        g_theta = -(X[obs].T @ r) / sd - (X[cens].T @ lam) / sd + prec * (theta - m)
        if assumed:
            return f, g_theta
        g_s = -float(r @ r) + n_obs - float(lam @ z)
        return f, np.append(g_theta, g_s)

    # the start: least squares on every record at its value (censored ones at their bound)
    A0 = X.T @ X + np.diag(prec)
    theta0 = np.linalg.solve(A0, X.T @ y + prec * m)
    r0 = y - X @ theta0
    s0 = math.log(max(math.sqrt(float(r0 @ r0) / max(n - k, 1)), 0.05))
    v0 = theta0 if assumed else np.append(theta0, s0)
    res = minimize(objective, v0, jac=True, method="BFGS", options={"gtol": 1e-9, "maxiter": 2000})
    theta, s = split(res.x)
    sd = math.exp(s)
    z = (y[cens] - X[cens] @ theta) / sd
    lam = np.exp(-0.5 * z**2 - 0.5 * math.log(2 * math.pi) - log_ndtr(-z))
    w = np.ones(n)
    w[cens] = lam * (lam - z)
    H = (X.T * w) @ X / sd**2
    cov = np.linalg.inv(H + np.diag(prec))
    dof = n - float(np.trace(cov @ H))
    return _fit_tuple(theta, cov, sd, dof, assumed)


def _part(features: Sequence[str], recs: Sequence[Record], offsets: Sequence[float], censoring: str) -> Part:
    """One part's fit: `censoring` "spent" (sources: a record is what it spent, reached or not) or
    "censored" (targets: one that never reached its threshold is censored at what it spent)."""
    censored = [censoring == "censored" and not r.reached for r in recs]
    coef, cov, sd, dof, assumed = fit_part(
        features,
        [r.x for r in recs],
        [math.log(max(r.interactions, 1)) for r in recs],
        offsets,
        censored,
    )
    unreached = sum(not r.reached for r in recs)
    return Part(
        tuple(features),
        coef,
        cov,
        sd,
        len(recs),
        dof,
        censored=sum(censored),
        unreached=unreached if censoring == "spent" else 0,
        sd_assumed=assumed,
    )


def fit(records: Iterable[Record], environment: str = CRAFTING_ID) -> CostModel:
    """The model of `records`: each part fitted on its own records (the scratch part first, as it offsets
    the target after transfer and the baselines). A part without usable records is left out."""
    recs = list(records)
    parts: dict[str, Part] = {}
    methods: dict[str, Part] = {}
    by = {p: [r for r in recs if r.part == p] for p in ("source", "scratch", "transfer", "method")}
    if by["source"]:
        parts["source"] = _part(FEATURES["source"], by["source"], [0.0] * len(by["source"]), "spent")
    if any(r.reached for r in by["scratch"]):
        parts["scratch"] = _part(FEATURES["scratch"], by["scratch"], [0.0] * len(by["scratch"]), "censored")
    if "scratch" in parts:
        s = parts["scratch"]

        def off(rs: list[Record]) -> list[float]:
            return [s.mean(r.target_x or {}) for r in rs]

        if any(r.reached for r in by["transfer"]):
            parts["transfer"] = _part(FEATURES["transfer"], by["transfer"], off(by["transfer"]), "censored")
        for name in sorted({r.method for r in by["method"]}):
            rs = [r for r in by["method"] if r.method == name]
            if any(r.reached for r in rs):
                methods[name] = _part(FEATURES["method"], rs, off(rs), "censored")
    return CostModel(environment, parts, methods)


# ---- the file -------------------------------------------------------------------------------------------
def _r(x: float) -> float:
    return round(float(x), DIGITS) + 0.0


def _part_doc(p: Part) -> dict[str, Any]:
    return {
        "features": list(p.features),
        "coefficients": {f: _r(c) for f, c in zip(p.features, p.coef, strict=True)},
        "prior": {f: (None if PRIORS[f] is None else list(PRIORS[f])) for f in p.features},
        # from the covariance as written, so a model read back writes the same bytes
        "posterior_sd": {f: _r(math.sqrt(max(0.0, _r(p.cov[i][i])))) for i, f in enumerate(p.features)},
        "covariance": [[_r(v) for v in row] for row in p.cov],
        "residual_sd": _r(p.sd),
        "records": p.records,
        "dof": _r(p.dof),
        "censored": p.censored,
        "unreached_kept": p.unreached,
        "sd_assumed": p.sd_assumed,
    }


FORM = {
    "source": "log I = a + b·log(side/12) + c·objects + d·inherits + e·(steps − 4) (interactions spent)",
    "scratch": "log I0 = a + b·log(side/12) + c·objects + e·(steps − 4)",
    "transfer": "log I_T = log I0(target) + a + b·not_accepting + c·jump + e·(steps − 4)",
    "method": "log I_m = log I0(target) + a + e·(steps − 4)",
    "total": "Fenton–Wilkinson log-normal of Σ sources + target after transfer",
    "fit": "penalised least squares on natural-log interactions; free intercepts, Gaussian priors on the"
    " other coefficients; σ² = RSS / (n − trace of the hat matrix); a part with censored records: the"
    " maximum a posteriori of the censored normal (Tobit) likelihood, covariance from its Hessian",
    "censored": "a target that never reached its threshold is censored at what it spent (counted in"
    " censored); a source's record is the interactions it spent, reached or not (counted in unreached_kept)",
}


def model_doc(model: CostModel) -> dict[str, Any]:
    return {
        "version": MODEL_VERSION,
        "environment": model.environment,
        "form": FORM,
        "parts": {name: _part_doc(p) for name, p in model.parts.items()},
        "methods": {name: _part_doc(p) for name, p in sorted(model.methods.items())},
        "fit": dict(model.fit),
    }


def model_text(model: CostModel) -> str:
    return json.dumps(model_doc(model), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def _read_part(d: Mapping[str, Any], name: str) -> Part:
    features = tuple(str(f) for f in d["features"])
    expected = FEATURES["method" if name.startswith("method:") else name]
    if features != expected:
        raise ValueError(f"part {name!r} has features {list(features)}, this version reads {list(expected)}")
    coef = tuple(float(d["coefficients"][f]) for f in features)
    cov = tuple(tuple(float(v) for v in row) for row in d["covariance"])
    if len(cov) != len(features) or any(len(row) != len(features) for row in cov):
        raise ValueError(f"part {name!r}: the covariance is not {len(features)}×{len(features)}")
    sd = float(d["residual_sd"])
    if not (sd > 0 and math.isfinite(sd)) or not all(math.isfinite(c) for c in coef):
        raise ValueError(f"part {name!r}: coefficients and residual_sd must be finite (and sd > 0)")
    return Part(
        features,
        coef,
        cov,
        sd,
        int(d["records"]),
        float(d["dof"]),
        int(d.get("censored", 0)),
        int(d.get("unreached_kept", 0)),
        bool(d.get("sd_assumed", False)),
    )


def parse_model(doc: Any) -> CostModel:
    """A model from its file's data; ValueError (or KeyError / TypeError) when it is not of that form."""
    if not isinstance(doc, dict):
        raise ValueError("not a JSON object")
    if doc.get("version") != MODEL_VERSION:
        raise ValueError(f"version {doc.get('version')!r}, this version of agclc reads {MODEL_VERSION!r}")
    parts = {str(n): _read_part(d, n) for n, d in doc["parts"].items()}
    unknown = set(parts) - {"source", "scratch", "transfer"}
    if unknown:
        raise ValueError(f"unknown parts {sorted(unknown)}")
    methods = {str(n): _read_part(d, f"method:{n}") for n, d in doc.get("methods", {}).items()}
    return CostModel(str(doc["environment"]), parts, methods, dict(doc.get("fit", {})))


def load_model(path: str | Path) -> CostModel:
    """A cost-model file (`agclc calibrate -o FILE`); CostModelError (E109) when it cannot be used."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise CostModelError(f"cannot read the cost model ({e})", file=path) from None
    try:
        return parse_model(json.loads(text))
    except (ValueError, KeyError, TypeError) as e:
        raise CostModelError(
            f"not a cost model: {e}",
            file=path,
            hints=("write one with `agclc calibrate RUN_DIR... -o FILE`",),
        ) from None


@cache
def shipped_model() -> CostModel:
    """The model fitted on the runs its `fit` section names (solver/data/cost_model.json)."""
    text = resources.files("solver").joinpath("data", SHIPPED).read_text(encoding="utf-8")
    return parse_model(json.loads(text))
