"""Independent oracle: the DFA of a formula built by ltlf2dfa's MONA encoding and the MONA tool itself.

Used by tests and benchmarks only (ltlf2dfa is imported lazily). The formula is printed in ltlf2dfa
syntax, fully parenthesised (there `X` is strong next, `WX` weak next, and `U`/`R` bind tighter than `&`;
there is no `W`, so `φ W ψ` is written `(φ U ψ) | G φ`), with atoms renamed `a0, a1, …` to fit its
lowercase identifiers. `MonaProgram(formula).mona_program()` gives the MONA program, which runs here as
`mona -q -u -w` in a temporary folder under our own timeout. MONA's state 0 is a dummy that reads one
letter before the trace, so the oracle DFA starts at its successor. States are numbered in breadth-first
order of MONA's own numbering (not the canonical numbering of `construct`); languages, not numberings,
are compared.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.dfa import DFA, Edge

MONA_TIMEOUT_S = 60.0


class OracleError(RuntimeError):
    """MONA failed, timed out, or printed something this adapter cannot read."""


def ltlf2dfa_syntax(f: F.Formula, names: dict[str, str]) -> str:
    """`f` in ltlf2dfa's syntax, every operand parenthesised; `names` maps atoms to ltlf2dfa identifiers."""

    def go(g: F.Formula) -> str:
        match g:
            case F.Atom(name):
                return names[name]
            case F.Const(value):
                return "true" if value else "false"
            case F.Last():
                return "last"
            case F.Not(arg):
                return f"!({go(arg)})"
            case F.Next(arg):
                return f"X({go(arg)})"
            case F.WeakNext(arg):
                return f"WX({go(arg)})"
            case F.Eventually(arg):
                return f"F({go(arg)})"
            case F.Always(arg):
                return f"G({go(arg)})"
            case F.WeakUntil(left, right):
                return f"((({go(left)}) U ({go(right)})) | G({go(left)}))"
        symbol = {F.And: "&", F.Or: "|", F.Implies: "->", F.Iff: "<->", F.Until: "U", F.Release: "R"}
        if type(g) in symbol:
            return f"(({go(g.left)}) {symbol[type(g)]} ({go(g.right)}))"  # type: ignore[attr-defined]
        raise TypeError(f"not an LTLf formula node: {g!r}")

    return go(f)


def mona_program(f: F.Formula, atoms: tuple[str, ...]) -> str:
    from ltlf2dfa.base import MonaProgram
    from ltlf2dfa.parser.ltlf import LTLfParser

    names = {a: f"a{i}" for i, a in enumerate(atoms)}
    text = ltlf2dfa_syntax(f, names)
    # ltlf2dfa's parser and encoder recurse once per parenthesis level
    previous = sys.getrecursionlimit()
    sys.setrecursionlimit(max(previous, 50 * len(text) + 1000))
    try:
        return MonaProgram(LTLfParser()(text)).mona_program()
    finally:
        sys.setrecursionlimit(previous)


def run_mona(program: str, timeout_s: float = MONA_TIMEOUT_S) -> str:
    with tempfile.TemporaryDirectory(prefix="agcl-mona-") as tmp:
        path = Path(tmp) / "formula.mona"
        path.write_text(program)
        try:
            done = subprocess.run(
                ["mona", "-q", "-u", "-w", str(path)], capture_output=True, text=True, timeout=timeout_s
            )
        except subprocess.TimeoutExpired as exc:
            raise OracleError(f"MONA did not finish within {timeout_s} s") from exc
    if done.returncode != 0 or "Transitions:" not in done.stdout:
        raise OracleError(f"MONA failed (exit {done.returncode}): {done.stderr.strip() or done.stdout[:500]}")
    return done.stdout


_TRANSITION = re.compile(r"State (\d+): ([01X]*) -> state (\d+)")


def _read(output: str) -> tuple[list[str], set[int], dict[int, list[tuple[str, int]]]]:
    header = re.search(r"DFA for formula with free variables:([^\n]*)", output)
    accepting_line = re.search(r"Accepting states:([^\n]*)", output)
    if header is None or accepting_line is None or "Transitions:" not in output:
        raise OracleError("unexpected MONA output: no DFA header")
    moves: dict[int, list[tuple[str, int]]] = {}
    for src, bits, dst in _TRANSITION.findall(output.split("Transitions:", 1)[1]):
        moves.setdefault(int(src), []).append((bits, int(dst)))
    return header.group(1).split(), {int(s) for s in accepting_line.group(1).split()}, moves


def _reachable(moves: dict[int, list[tuple[str, int]]]) -> list[int]:
    """MONA states reachable from the successor of the dummy state 0, in breadth-first order."""
    start = moves[0][0][1]
    order = [start]
    seen = {start}
    for src in order:
        for _, dst in moves[src]:
            if dst not in seen:
                seen.add(dst)
                order.append(dst)
    return order


def mona_state_count(output: str) -> int:
    """The number of states of the oracle DFA, without building it (for large outputs)."""
    return len(_reachable(_read(output)[2]))


def parse_mona(output: str, atoms: tuple[str, ...]) -> DFA:
    """The DFA MONA printed, started at the successor of its dummy state 0, over `atoms` (renamed back)."""
    names, accepting, moves = _read(output)
    back = {f"A{i}": a for i, a in enumerate(atoms)}
    variables = [back[v] for v in names]
    order = _reachable(moves)
    number = {s: i for i, s in enumerate(order)}
    edges: dict[tuple[int, int], list] = {}
    for src in order:
        for bits, dst in moves[src]:
            cube = tuple(sorted((variables[k], b == "1") for k, b in enumerate(bits) if b != "X"))
            edges.setdefault((number[src], number[dst]), []).append(cube)
    return DFA(
        atoms=atoms,
        num_states=len(order),
        initial=0,
        accepting=frozenset(number[s] for s in order if s in accepting),
        edges=tuple(Edge(s, d, tuple(sorted(set(g)))) for (s, d), g in sorted(edges.items())),
    )


def mona_dfa(f: F.Formula, atoms: tuple[str, ...] | None = None, timeout_s: float = MONA_TIMEOUT_S) -> DFA:
    """The oracle DFA of `f` over `atoms` (default: the formula's atoms, sorted)."""
    alphabet = tuple(sorted(F.atoms(f))) if atoms is None else atoms
    return parse_mona(run_mona(mona_program(f, alphabet), timeout_s), alphabet)
