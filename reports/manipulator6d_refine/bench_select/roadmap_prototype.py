"""Prototype, not part of the planner (issue 15, 2026-12-25): a roadmap candidate beside the via search.

N configurations drawn uniformly in the joint box, "over" times as many first and the N of least tr G kept,
joined to their k nearest (Euclidean), each edge priced by the midpoint rule on "pieces" pieces, scipy's Dijkstra
from start to goal; the path joins the via candidates and is refined with them.  Used by search_probe.py
(roadmap nodes=… k=… pieces=… over=…).  Findings in ../select.md, "Looked at, not adopted"."""
import numpy as np, torch
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree
import robotics.manipulator6d.plan as P
from robotics.common.planning import polyline_costs
from lorentz.geometry.cost import straight_paths

CONF = {"nodes": 512, "k": 10, "pieces": 8, "seed": 0, "over": 1}

def roadmap_path(metric, start, goal):
    rng = np.random.default_rng(CONF["seed"])
    n = CONF["nodes"]
    S = rng.uniform(-P.LIMIT, P.LIMIT, (n * CONF["over"], 6))
    if CONF["over"] > 1:
        with torch.no_grad():
            tr = torch.diagonal(metric(torch.from_numpy(S)), dim1=-2, dim2=-1).sum(-1).numpy()
        S = S[np.argsort(tr)[:n]]
    X = np.concatenate([start[None], goal[None], S])
    tree = cKDTree(X)
    _, nb = tree.query(X, CONF["k"] + 1)
    i = np.repeat(np.arange(len(X)), CONF["k"]); j = nb[:, 1:].ravel()
    a, b = np.minimum(i, j), np.maximum(i, j)
    pairs = np.unique(np.stack([a, b], 1), axis=0)
    segs = straight_paths(X[pairs[:, 0]], X[pairs[:, 1]], CONF["pieces"] + 1)
    c = polyline_costs(metric, torch.from_numpy(segs)).numpy()
    W = coo_matrix((np.concatenate([c, c]), (np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]]))), shape=(len(X), len(X))).tocsr()
    dist, pred = dijkstra(W, indices=0, return_predecessors=True)
    if not np.isfinite(dist[1]):
        return None
    path, v = [], 1
    while v != -9999:
        path.append(v); v = pred[v]
    ends = X[path[::-1]]
    pts = P._leg_polylines(ends[None], CONF["pieces"])[0]
    return float(dist[1]), pts

_orig = P.via_search
def via_search(metric, start, goal, cfg):
    out = _orig(metric, start, goal, cfg)
    r = roadmap_path(metric, start, goal)
    if r is not None:
        out.append((r[0], r[1], "via"))
    return out
def install():
    P.via_search = via_search
