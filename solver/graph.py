"""The explicit layered candidate graph (networkx): a second oracle on small instances.

One DAG per trace path: a source node (the path's origin, when the jump score charges the first step), one
layer per slot holding every configuration of that slot, and the target; an edge between consecutive layers
weighs the jump between its two tasks. A candidate is a source → target path, so the best candidate of a
trace path is a shortest path (Bellman–Ford: the signed `paper` jumps can be negative; the graph has no
cycle), and a task or step lies in the η-DAG iff the shortest candidate through it has mean jump ≤ η.
It lists every configuration pair, so it is for tests and small instances only (`GRAPH_LIMIT` edges);
`solver.dag` computes the same without building the graph. Require / forbid patterns couple layers and are
not supported here.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx

from solver.candidates import TIE_TOL, DagEdge, MergedDag, TaskKey, target_key
from solver.instance import Instance
from solver.similarity import Scorer

GRAPH_LIMIT = 1_000_000
_SOURCE = ("source",)
_TARGET = ("target",)


@dataclass(frozen=True, slots=True)
class LayeredGraph:
    path: int
    graph: nx.DiGraph  # nodes: _SOURCE, (layer, config) per slot layer, _TARGET; edge attribute "jump"
    keys: dict  # graph node → TaskKey (the source has none)
    num_tasks: int


def layered_graph(instance: Instance, scorer: Scorer, path: int) -> LayeredGraph:
    """The candidate graph of one trace path."""
    if instance.require or instance.forbid:
        raise ValueError("the layered-graph oracle does not support require / forbid patterns")
    slots = instance.paths[path].slots
    sizes = [1, *(instance.slots[s].size() for s in slots), 1]
    if sum(a * b for a, b in zip(sizes, sizes[1:], strict=False)) > GRAPH_LIMIT:  # before listing a layer
        raise ValueError(f"the layered graph would exceed {GRAPH_LIMIT} edges")
    layers = [[(k, c) for c in instance.slots[s].configs()] for k, s in enumerate(slots)]
    scores = {_TARGET: scorer.scores(None, ())}
    keys: dict = {_TARGET: target_key(instance)}
    for k, layer in enumerate(layers):
        for node in layer:
            scores[node] = scorer.scores(slots[k], node[1])
            keys[node] = (instance.slots[slots[k]].node, node[1], instance.slots[slots[k]].goal_of(node[1]))
    origin = scorer.origin(path)
    g = nx.DiGraph()
    g.add_nodes_from([_SOURCE, _TARGET, *(n for layer in layers for n in layer)])
    chain = [[_SOURCE], *layers, [_TARGET]]
    for a_layer, b_layer in zip(chain, chain[1:], strict=False):
        for a in a_layer:
            for b in b_layer:
                # the source anchors the chain; its step costs only when the score charges the origin
                if a == _SOURCE:
                    jump = 0.0 if origin is None else scorer.jump_between(origin, scores[b])
                else:
                    jump = scorer.jump_between(scores[a], scores[b])
                g.add_edge(a, b, jump=jump)
    return LayeredGraph(path, g, keys, instance.paths[path].num_tasks)


def _distances(lg: LayeredGraph) -> tuple[dict, dict]:
    forward = nx.single_source_bellman_ford_path_length(lg.graph, _SOURCE, weight="jump")
    backward = nx.single_source_bellman_ford_path_length(lg.graph.reverse(copy=False), _TARGET, weight="jump")
    return forward, backward


def best_mean_jump(instance: Instance, jump: str) -> float:
    """The least mean jump over every candidate of every trace path."""
    scorer = Scorer.of(instance, jump)
    best = float("inf")
    for i in range(len(instance.paths)):
        lg = layered_graph(instance, scorer, i)
        best = min(
            best, nx.bellman_ford_path_length(lg.graph, _SOURCE, _TARGET, weight="jump") / lg.num_tasks
        )
    return best


def eta_dag(instance: Instance, jump: str, eta: float) -> MergedDag:
    """Every task and step on some candidate with mean jump ≤ η, equal tasks merged across trace paths.
    (`kept` is not counted here: it is the number of candidates, which the graph does not list.)"""
    scorer = Scorer.of(instance, jump)
    vertices: set[TaskKey] = set()
    edges: set[DagEdge] = set()
    for i in range(len(instance.paths)):
        lg = layered_graph(instance, scorer, i)
        forward, backward = _distances(lg)
        budget = eta * lg.num_tasks + TIE_TOL * lg.num_tasks
        for a, b, w in lg.graph.edges(data="jump"):
            if forward[a] + w + backward[b] <= budget:
                if a != _SOURCE:
                    vertices.add(lg.keys[a])
                    edges.add((lg.keys[a], lg.keys[b]))
                vertices.add(lg.keys[b])
    return MergedDag(frozenset(vertices), frozenset(edges), -1)
