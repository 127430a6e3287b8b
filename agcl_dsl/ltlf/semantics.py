"""Direct LTLf semantics on a finite, non-empty trace, written from the definitions (independent of the DFA
code).

`holds(φ, σ)` is `σ, 0 ⊨ φ` where position i of σ is the set of atoms true there, `X` is strong next,
`WX` weak next, `last` the final position, and `U`, `W`, `R` are strong until, weak until and release.
"""

from __future__ import annotations

from collections.abc import Sequence

from agcl_dsl.ltlf import formula as F


def holds(formula: F.Formula, trace: Sequence[frozenset[str]]) -> bool:
    if not trace:
        raise ValueError("LTLf semantics here are over non-empty traces")
    n = len(trace)
    memo: dict[tuple[int, int], bool] = {}  # keyed by node identity: only nodes of `formula` are evaluated

    def at(f: F.Formula, i: int) -> bool:
        key = (id(f), i)
        if key not in memo:
            memo[key] = evaluate(f, i)
        return memo[key]

    def evaluate(f: F.Formula, i: int) -> bool:
        match f:
            case F.Atom(name):
                return name in trace[i]
            case F.Const(value):
                return value
            case F.Last():
                return i == n - 1
            case F.Not(arg):
                return not at(arg, i)
            case F.And(left, right):
                return at(left, i) and at(right, i)
            case F.Or(left, right):
                return at(left, i) or at(right, i)
            case F.Implies(left, right):
                return not at(left, i) or at(right, i)
            case F.Iff(left, right):
                return at(left, i) == at(right, i)
            case F.Next(arg):
                return i + 1 < n and at(arg, i + 1)
            case F.WeakNext(arg):
                return i + 1 >= n or at(arg, i + 1)
            case F.Eventually(arg):
                return any(at(arg, j) for j in range(i, n))
            case F.Always(arg):
                return all(at(arg, j) for j in range(i, n))
            case F.Until(left, right):
                return any(at(right, j) and all(at(left, k) for k in range(i, j)) for j in range(i, n))
            case F.WeakUntil(left, right):
                strong = any(at(right, j) and all(at(left, k) for k in range(i, j)) for j in range(i, n))
                return strong or all(at(left, j) for j in range(i, n))
            case F.Release(left, right):
                return all(at(right, j) or any(at(left, k) for k in range(i, j)) for j in range(i, n))
        raise TypeError(f"not an LTLf formula node: {f!r}")

    return at(formula, 0)
