"""Edge guards from a class decision diagram: one simplified DNF guard per destination.

The paths of a reduced ordered diagram give disjoint cubes; for a destination reached by several paths
the cubes are expanded (a literal is dropped while the larger cube still leads only to that destination)
and made irredundant (a cube covered by the others is removed), so `tree | rock` is printed rather than
`tree | !tree & rock`. Every step is a fixed-order function of the diagram, so guards are deterministic.
Above `SIMPLIFY_MAX_CUBES` path cubes for one destination (a large propositional part in the formula) the
disjoint path cubes are kept as they are: still exact, not simplified.
"""

from __future__ import annotations

from agcl_dsl.ltlf.dfa import Cube, Guard, Literal
from agcl_dsl.ltlf.minimise import ClassDiagram

_Cube = dict[int, bool]

SIMPLIFY_MAX_CUBES = 256


def _paths(cd: ClassDiagram, root: int, literals: list[tuple[Literal, Literal]]) -> dict[int, list[Cube]]:
    """Destination class -> path cubes (literals in variable order), destinations in low-first reach order."""
    out: dict[int, list[Cube]] = {}
    path: list[Literal] = []
    var, hi, lo = cd.var, cd.hi, cd.lo

    def walk(n: int) -> None:
        if n < 0:
            out.setdefault(-n - 1, []).append(tuple(path))
            return
        neg, pos = literals[var[n]]
        path.append(neg)
        walk(lo[n])
        path[-1] = pos
        walk(hi[n])
        path.pop()

    walk(root)
    return out


def _covered(cd: ClassDiagram, node: int, cube: _Cube, leaf: int) -> bool:
    """Whether every letter in `cube` leads from `node` to `leaf`."""
    if node < 0:
        return node == leaf
    v = cd.var[node]
    if v in cube:
        return _covered(cd, cd.hi[node] if cube[v] else cd.lo[node], cube, leaf)
    return _covered(cd, cd.hi[node], cube, leaf) and _covered(cd, cd.lo[node], cube, leaf)


def _tautology(cubes: list[_Cube]) -> bool:
    if any(not c for c in cubes):
        return True
    if not cubes:
        return False
    v = min(cubes[0])
    return all(
        _tautology([{k: p for k, p in c.items() if k != v} for c in cubes if c.get(v, value) == value])
        for value in (True, False)
    )


def _simplify(cd: ClassDiagram, root: int, leaf: int, cubes: list[_Cube]) -> list[_Cube]:
    expanded: list[_Cube] = []
    for cube in cubes:
        cube = dict(cube)
        for v in sorted(cube):
            trial = {k: p for k, p in cube.items() if k != v}
            if _covered(cd, root, trial, leaf):
                cube = trial
        expanded.append(cube)
    unique: list[_Cube] = []
    for cube in sorted(expanded, key=lambda c: (len(c), sorted(c.items()))):
        if not any(u.items() <= cube.items() for u in unique):
            unique.append(cube)
    kept = list(unique)
    for cube in sorted(unique, key=lambda c: (-len(c), sorted(c.items()))):
        others = [c for c in kept if c is not cube]
        restricted = [
            {k: p for k, p in o.items() if k not in cube}
            for o in others
            if all(cube.get(k, p) == p for k, p in o.items())
        ]
        if others and _tautology(restricted):
            kept = others
    return kept


def edge_guards(cd: ClassDiagram, root: int, atoms: tuple[str, ...]) -> list[tuple[int, Guard]]:
    """`(destination class, guard)` pairs for the transition function `root`, in low-first reach order."""
    literals = [((a, False), (a, True)) for a in atoms]
    index = {a: v for v, a in enumerate(atoms)}
    name_ordered = list(atoms) == sorted(atoms)
    out: list[tuple[int, Guard]] = []
    for dst, cubes in _paths(cd, root, literals).items():
        if len(cubes) == 1:
            guard: Guard = (cubes[0] if name_ordered else tuple(sorted(cubes[0])),)
        elif len(cubes) > SIMPLIFY_MAX_CUBES:
            guard = tuple(sorted(tuple(sorted(c)) for c in cubes))
        else:
            as_maps = [{index[a]: p for a, p in c} for c in cubes]
            simple = _simplify(cd, root, -dst - 1, as_maps)
            guard = tuple(sorted(tuple(sorted(literals[v][p] for v, p in c.items())) for c in simple))
        out.append((dst, guard))
    return out
