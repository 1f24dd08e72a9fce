"""Decision making on a front: the knee, the pseudo-weight design, the extremes.

On objectives normalised to [0, 1] by the front's ideal and nadir (pymoo's decision
makers compare raw differences across objectives, so the scales must agree):

- knee: pymoo ``HighTradeoffPoints`` (the designs whose least trade-off to their
  neighbours, sacrifice per unit gain, is an outlier), the front's extremes excluded (an
  end of the front has neighbours on one side only, so its trade-off is often an
  "outlier" without being a knee). Among several candidates, and when it finds none, the
  design farthest from the line (hyperplane) through the extremes, the classic knee of a
  bent front; with more than two objectives and no candidate, the design nearest the
  ideal point;
- pseudo-weights: pymoo ``PseudoWeights`` with the configured weights (one per objective,
  normalised to sum 1: a larger weight favours that objective);
- extremes: the best design in each objective.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import front as fr


def _normalised(F):
    ideal, nadir = fr.bounds(F)
    return (F - ideal) / (nadir - ideal)


def _bend(Fn):
    """Distance of each normalised point from the line through the two extremes (2-D),
    or from the hyperplane through the m extremes; None if they do not span one."""
    n, m = Fn.shape
    ext = Fn[[int(np.argmin(Fn[:, j])) for j in range(m)]]
    if m == 2:
        a, b = ext
        d = b - a
        length = np.linalg.norm(d)
        if length == 0:
            return None
        return np.abs(d[0] * (Fn[:, 1] - a[1]) - d[1] * (Fn[:, 0] - a[0])) / length
    try:
        normal = np.linalg.solve(ext, np.ones(m))  # plane n.x = 1 through the extremes
    except np.linalg.LinAlgError:
        return None
    return (1.0 - Fn @ normal) / np.linalg.norm(normal)


def knee_index(F) -> int:
    """Index (into F, minimised (n, m)) of the knee."""
    F = np.atleast_2d(np.asarray(F, dtype=float))
    n, m = F.shape
    if n <= 2:
        return 0 if n == 1 else int(np.argmin(np.linalg.norm(_normalised(F), axis=1)))
    Fn = _normalised(F)
    extremes = {int(np.argmin(Fn[:, j])) for j in range(m)}
    cand = np.array([], dtype=int)
    try:
        from pymoo.mcdm.high_tradeoff import HighTradeoffPoints

        with np.errstate(all="ignore"):
            idx = HighTradeoffPoints().do(Fn)
        if idx is not None:
            cand = np.array([i for i in np.atleast_1d(idx).astype(int) if i not in extremes], dtype=int)
    except (ValueError, ZeroDivisionError, FloatingPointError):
        pass
    bend = _bend(Fn)
    if bend is None:
        pool = cand if cand.size else np.arange(n)
        return int(pool[np.argmin(np.linalg.norm(Fn[pool], axis=1))])
    pool = cand if cand.size else np.array([i for i in range(n) if i not in extremes] or list(range(n)))
    return int(pool[np.argmax(bend[pool])])


def pseudo_weight_index(F, weights) -> int:
    """Index of the design whose pseudo-weights are nearest ``weights`` (pymoo ``PseudoWeights``)."""
    from pymoo.mcdm.pseudo_weights import PseudoWeights

    F = np.atleast_2d(np.asarray(F, dtype=float))
    if len(F) == 1:
        return 0
    w = np.asarray(weights, dtype=float)
    return int(PseudoWeights(w / w.sum()).do(_normalised(F)))


def pick(front: pd.DataFrame, objectives, weights=None, extremes=True) -> pd.DataFrame:
    """The chosen designs of a front, one row each, with a ``role`` column.

    A design chosen for several roles appears once, its roles joined by "; ". Order: knee,
    pseudo-weights, extremes in the objectives' order.
    """
    if front.empty:
        return front.assign(role=pd.Series(dtype=object))
    F = fr.minimised(front, objectives)
    roles: dict[int, list[str]] = {}
    roles.setdefault(knee_index(F), []).append("knee")
    if weights is not None:
        w = ", ".join(f"{x:g}" for x in weights)
        roles.setdefault(pseudo_weight_index(F, weights), []).append(f"pseudo-weights ({w})")
    if extremes:
        for j, (metric, sense) in enumerate(objectives):
            roles.setdefault(int(np.argmin(F[:, j])), []).append(f"best {metric}")
    rows = front.iloc[list(roles)].copy()
    rows.insert(0, "role", ["; ".join(r) for r in roles.values()])
    return rows


__all__ = ["knee_index", "pseudo_weight_index", "pick"]
