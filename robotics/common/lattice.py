"""The metric tabulated on a whole grid, and the exact shortest path of its graph (any d).

A lazy A* (``robotics.common.planning.astar`` with ``LazyEdgeCosts``) prices only the nodes it expands; on a
learned metric whose cheap regions lure it sideways it can expand much of the grid one batch
at a time.  When the grid is small enough to tabulate (at most 9⁶ = 531 441 joint configurations), it
is cheaper to price it all at once and let a compiled Dijkstra search the whole graph:

  forms    a[v, k] = δ_kᵀ G(x_v) δ_k for every node v and every move δ_k = o_k ⊙ h of one half
           of a neighbour set closed under negation (o and −o give the same form): one field
           call per chunk of nodes, size · d(d+1)/2 numbers never kept, (size, M/2) kept
  edges    c(v, v + o_k) = sqrt(½ (a[v, k] + a[v + o_k, k])) = sqrt(δᵀ Ḡ δ),
           Ḡ = ½ (G(x_v) + G(x_v + δ))                                  (node-averaged rule)
           symmetric, so the graph is undirected, one entry per edge
  search   scipy.sparse.csgraph.dijkstra from the start node: the graph's exact shortest path,
           the one an A* with an admissible heuristic returns, at C speed

The node-averaged rule stands in for the midpoint rule sqrt(δᵀ G(m) δ), m = x_v + δ/2, of
``robotics.common.planning.metric_cost``: it needs G at the nodes only (size evaluations instead of one per
edge, ~36× fewer for the 6D ``pairs`` set).  Both are one-point-per-end quadratures of the
same edge integral; they agree to O(|δ|²) where G is smooth, and neither sees an obstacle that
lies wholly between two nodes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import torch
from scipy.sparse.csgraph import dijkstra

from robotics.common.planning import Grid, Metric, predecessor_path, reverse_slots


def half_offsets(offsets: np.ndarray) -> np.ndarray:
    """One offset of each ± pair (M/2, d) of a set closed under negation."""
    offsets = np.asarray(offsets, dtype=np.int64)
    rev = reverse_slots(offsets)
    if rev is None:
        raise ValueError("the neighbour set must be closed under negation (the lattice graph is undirected)")
    return offsets[np.arange(len(offsets)) < rev]


def node_forms(grid: Grid, half: np.ndarray, metric: Metric, chunk: int = 1 << 14) -> np.ndarray:
    """a: (size, M/2) float64, a[v, k] = δ_kᵀ G(x_v) δ_k with δ_k = half[k] ⊙ grid.spacing."""
    delta = torch.from_numpy(half * grid.spacing)  # (M/2, d)
    out = np.empty((grid.size, len(half)))
    with torch.no_grad():
        for s in range(0, grid.size, chunk):
            x = torch.from_numpy(grid.coords(np.arange(s, min(s + chunk, grid.size))))
            G = metric(x).to(torch.float64)  # (c, d, d)
            out[s:s + len(x)] = torch.einsum("ki,cij,kj->ck", delta, G, delta).clamp_min(0.0).numpy()
    return out


def lattice_graph(grid: Grid, half: np.ndarray, forms: np.ndarray) -> sp.csr_matrix:
    """The undirected graph (size, size): row v holds the M/2 moves v → v + o_k with weight
    sqrt(½ (a[v, k] + a[v + o_k, k])); a move that leaves the grid is stored as a self-loop
    v → v (which no shortest path uses), so every row has M/2 entries and the CSR arrays are
    written directly, without a sort."""
    shape = np.asarray(grid.shape)
    stride = np.asarray([int(np.prod(shape[a + 1:])) for a in range(len(shape))])
    idx = np.stack(np.unravel_index(np.arange(grid.size), grid.shape), axis=-1).astype(np.int32)
    src = np.arange(grid.size)
    cols = np.empty((grid.size, len(half)), dtype=np.int64)
    vals = np.empty((grid.size, len(half)))
    for k, o in enumerate(half):
        ok = np.ones(grid.size, dtype=bool)
        for a in np.nonzero(o)[0]:  # only the moving axes can leave the grid
            ok &= (idx[:, a] + o[a] >= 0) & (idx[:, a] + o[a] < shape[a])
        dst = np.where(ok, src + int(o @ stride), src)
        cols[:, k] = dst
        # weights are ≥ sqrt(λ_floor)·|δ| > 0 for the robotics metrics; a zero would read as
        # "no edge" to csgraph, so it is lifted to the smallest positive float
        vals[:, k] = np.maximum(np.sqrt(0.5 * (forms[:, k] + forms[dst, k])), np.finfo(np.float64).tiny)
    indptr = np.arange(0, grid.size * len(half) + 1, len(half), dtype=np.int64)
    return sp.csr_matrix((vals.ravel(), cols.ravel(), indptr), shape=(grid.size, grid.size))


@dataclass
class LatticePath:
    nodes: list[int] | None  # flat indices start … goal; None if the goal is unreachable
    cost: float  # graph length of the path
    seconds: dict  # field (forms), graph, search


def lattice_shortest_path(grid: Grid, offsets: np.ndarray, metric: Metric, start: int, goal: int,
                          chunk: int = 1 << 14) -> LatticePath:
    """The exact shortest path from ``start`` to ``goal`` (flat node indices) on the
    node-averaged graph of ``metric`` over the whole grid, with the time each stage took."""
    half = half_offsets(offsets)
    t0 = time.perf_counter()
    forms = node_forms(grid, half, metric, chunk)
    t1 = time.perf_counter()
    graph = lattice_graph(grid, half, forms)
    del forms
    t2 = time.perf_counter()
    dist, pred = dijkstra(graph, directed=False, indices=start, return_predecessors=True)
    t3 = time.perf_counter()
    secs = {"field": t1 - t0, "graph": t2 - t1, "search": t3 - t2}
    if not math.isfinite(dist[goal]):
        return LatticePath(None, math.inf, secs)
    return LatticePath(predecessor_path(pred, goal), float(dist[goal]), secs)
