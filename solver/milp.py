"""A small mixed-integer linear model (variables, rows, objective) and the backends that solve it.

The search states its problems here once; a backend turns them into a solver call. Backends (name → what it
can do): `cvxpy` builds a cvxpy problem and solves MILPs with HiGHS and LPs with Clarabel; `highs` passes the
same matrices to HiGHS through scipy (no cvxpy import: about 1.2 s faster to start). Both are asked for exact
optima (zero MIP gap, tight feasibility tolerances) so that their answers agree (tested). The default is
`cvxpy`, the project's modelling layer; `--backend highs` is the fast path for scripts that compile often.
cvxpy is imported only inside `_solve_cvxpy`, i.e. only when a problem reaches it: the graph curricula of the
shipped examples are solved by `solver.subdag` and never do.

Why matrices rather than cvxpy expressions: the rows are assembled here (`LinearModel.matrices`) and handed to
cvxpy as two matrix constraints. Stating the same model row by row in cvxpy's own scalar expressions (one
`sum(a * x[v]) >= lo` per row) was measured on the Turtlebot graph MILP (465 variables, 1,156 rows, load
average ~7 on the 2 cores): 2.4–2.6 s to build the expressions and 7.7–8.0 s for cvxpy to canonicalise them,
against 0.01–0.02 s and 0.02 s for the matrix form — far over the 2 s compile budget, so the maths lives in
`solver.formulate` (one function per block of rows, named as in docs/curriculum.md) and cvxpy sees matrices.

Bounded work: `time_limit(seconds)` puts one deadline on every solve made inside it (`solver.compile` wraps
the whole search: `--time-limit S`, default `TIME_LIMIT`); each solve is given what is left of it, and a
solve that is stopped by it, or begins after it, raises `TimeLimitReached` (a `LimitExceeded`, E107 from
`compile`). An answer found within the limit is the same exact optimum as without one.
"""

from __future__ import annotations

import os
import sys
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field

import numpy as np

from solver.instance import LimitExceeded

INF = float("inf")
BACKENDS = ("cvxpy", "highs")
TIME_LIMIT = 10.0  # seconds of solver time per compile (`agclc compile --time-limit S`)
_DEADLINE: ContextVar[tuple[float, float] | None] = ContextVar("deadline", default=None)  # (limit, end)


class TimeLimitReached(LimitExceeded):
    """The search's solves ran past the compile's time limit."""

    def __init__(self, limit: float):
        super().__init__(
            f"the curriculum search's solver ran past the time limit of {limit:g} s",
            setting="curriculum",
            hint=f"raise it with `agclc compile --time-limit S` (now {limit:g}), or narrow the search: fewer"
            " task patterns, a smaller max_tasks, or ranges the environment can build",
        )


@contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Every `solve` inside shares one deadline `seconds` from now."""
    token = _DEADLINE.set((seconds, time.monotonic() + seconds))
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def _time_left() -> float | None:
    """Seconds before the deadline (None: no limit); raises TimeLimitReached when it has passed."""
    deadline = _DEADLINE.get()
    if deadline is None:
        return None
    left = deadline[1] - time.monotonic()
    if left <= 0:
        raise TimeLimitReached(deadline[0])
    return left


def _stopped_by_time() -> TimeLimitReached:
    deadline = _DEADLINE.get()
    return TimeLimitReached(deadline[0] if deadline is not None else 0.0)


@dataclass(frozen=True, slots=True)
class Solution:
    status: str  # "optimal" | "infeasible" | other solver status words
    x: np.ndarray
    objective: float
    backend: str  # e.g. "cvxpy/HIGHS"


@dataclass
class LinearModel:
    lb: list[float] = field(default_factory=list)
    ub: list[float] = field(default_factory=list)
    integer: list[bool] = field(default_factory=list)
    rows: list[tuple[dict[int, float], float, float]] = field(default_factory=list)
    objective: dict[int, float] = field(default_factory=dict)

    def var(self, lb: float, ub: float, integer: bool = False) -> int:
        self.lb.append(lb)
        self.ub.append(ub)
        self.integer.append(integer)
        return len(self.lb) - 1

    def binary(self) -> int:
        return self.var(0.0, 1.0, True)

    def add(self, coeffs: dict[int, float], lo: float = -INF, hi: float = INF) -> None:
        """lo ≤ Σ coeffs[v]·x_v ≤ hi."""
        self.rows.append((dict(coeffs), lo, hi))

    def has_integers(self) -> bool:
        return any(self.integer)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        from scipy.sparse import csr_matrix

        data, ri, ci = [], [], []
        for r, (coeffs, _, _) in enumerate(self.rows):
            for v, a in coeffs.items():
                if a != 0:
                    data.append(a)
                    ri.append(r)
                    ci.append(v)
        a = csr_matrix((data, (ri, ci)), shape=(len(self.rows), len(self.lb)))
        lo = np.array([r[1] for r in self.rows], dtype=float)
        hi = np.array([r[2] for r in self.rows], dtype=float)
        c = np.zeros(len(self.lb))
        for v, w in self.objective.items():
            c[v] += w
        return a, lo, hi, c


_HIGHS_OPTIONS = {
    "mip_rel_gap": 0.0,
    "mip_abs_gap": 1e-10,
    "primal_feasibility_tolerance": 1e-9,
    "mip_feasibility_tolerance": 1e-9,
    "random_seed": 0,
    "threads": 1,
    "output_flag": False,
}


@contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence file descriptor 1 (HiGHS prints a banner from C++ when cvxpy creates it)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _solve_cvxpy(model: LinearModel, left: float | None) -> Solution:
    """The model as a cvxpy problem over matrices (module docstring: why not row by row)."""
    import cvxpy as cp

    a, lo, hi, c = model.matrices()
    n = len(model.lb)
    is_int = np.array(model.integer, dtype=bool)
    order = np.concatenate([np.flatnonzero(is_int), np.flatnonzero(~is_int)])
    n_int = int(is_int.sum())
    parts = []
    if n_int:
        parts.append(cp.Variable(n_int, integer=True))
    if n - n_int:
        parts.append(cp.Variable(n - n_int))
    x = cp.hstack(parts) if len(parts) > 1 else parts[0]
    a, c = a[:, order], c[order]
    lb, ub = np.array(model.lb)[order], np.array(model.ub)[order]
    cons = []
    for vec, op in ((lb, "ge"), (ub, "le")):
        idx = np.flatnonzero(np.isfinite(vec))
        if len(idx):
            cons.append(x[idx] >= vec[idx] if op == "ge" else x[idx] <= vec[idx])
    for vec, op in ((lo, "ge"), (hi, "le")):
        idx = np.flatnonzero(np.isfinite(vec))
        if len(idx):
            expr = a[idx] @ x
            cons.append(expr >= vec[idx] if op == "ge" else expr <= vec[idx])
    prob = cp.Problem(cp.Minimize(c @ x), cons)
    if n_int:
        solver, opts = cp.HIGHS, dict(_HIGHS_OPTIONS)
    else:
        solver, opts = cp.CLARABEL, {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}
    if left is not None:
        opts["time_limit"] = left
    with _quiet_stdout(), warnings.catch_warnings():
        # a solve cut by the time limit is "inaccurate"; `solve` reports that as TimeLimitReached
        warnings.filterwarnings("ignore", message="Solution may be inaccurate")
        prob.solve(solver=solver, **opts)
    status = "optimal" if prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) else str(prob.status)
    value = np.full(n, np.nan)
    if x.value is not None:
        value[order] = np.asarray(x.value, dtype=float)
    obj = float(prob.value) if status == "optimal" else float("nan")
    return Solution(status, value, obj, f"cvxpy/{solver}")


def _solve_highs(model: LinearModel, left: float | None) -> Solution:
    from scipy.optimize import Bounds, LinearConstraint, milp

    a, lo, hi, c = model.matrices()
    cons = [LinearConstraint(a, lo, hi)] if len(model.rows) else []
    res = milp(
        c,
        integrality=np.array(model.integer, dtype=int),
        bounds=Bounds(np.array(model.lb), np.array(model.ub)),
        constraints=cons,
        options={"mip_rel_gap": 0.0, "presolve": True, **({"time_limit": left} if left is not None else {})},
    )
    if res.status == 1:  # "Iteration or time limit reached"
        raise _stopped_by_time()
    status = "optimal" if res.status == 0 else ("infeasible" if res.status == 2 else f"status {res.status}")
    x = np.asarray(res.x, dtype=float) if res.x is not None else np.full(len(model.lb), np.nan)
    obj = float(res.fun) if res.status == 0 else float("nan")
    return Solution(status, x, obj, "scipy/HIGHS")


DEFAULT_BACKEND = "cvxpy"


def solve(model: LinearModel, backend: str = DEFAULT_BACKEND) -> Solution:
    if not model.lb:  # nothing to choose: every row is a constant
        ok = all(lo <= 0.0 <= hi for _, lo, hi in model.rows)
        return Solution("optimal" if ok else "infeasible", np.zeros(0), 0.0, "none")
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; known: {', '.join(BACKENDS)}")
    left = _time_left()
    began = time.monotonic()
    sol = _solve_cvxpy(model, left) if backend == "cvxpy" else _solve_highs(model, left)
    if left is not None and time.monotonic() - began >= left:  # stopped by the limit, not by a proof
        raise _stopped_by_time()
    return sol
