"""Decision making on a front: the knee, the pseudo-weight design, the extremes.

On objectives normalised to [0, 1] by the front's ideal and nadir (pymoo's decision
makers compare raw differences across objectives, so the scales must agree):

- knee: pymoo ``HighTradeoffPoints`` (the designs whose least trade-off to their
  neighbours, sacrifice per unit gain, is an outlier). When it finds several, the one
  nearest the ideal point; when it finds none (small or even fronts), the design farthest
  from the line through the two extremes (2 objectives) or nearest the ideal (more);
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


def knee_index(F) -> int:
    """Index (into F, minimised (n, m)) of the knee."""
    F = np.atleast_2d(np.asarray(F, dtype=float))
    n, m = F.shape
    if n <= 2:
        return 0 if n == 1 else int(np.argmin(np.linalg.norm(_normalised(F), axis=1)))
    Fn = _normalised(F)
    idx = None
    try:
        from pymoo.mcdm.high_tradeoff import HighTradeoffPoints

        with np.errstate(all="ignore"):
            idx = HighTradeoffPoints().do(Fn)
    except (ValueError, ZeroDivisionError, FloatingPointError):
        idx = None
    if idx is not None and len(np.atleast_1d(idx)):
        cand = np.atleast_1d(idx).astype(int)
        return int(cand[np.argmin(np.linalg.norm(Fn[cand], axis=1))])
    if m == 2:
        a, b = Fn[np.argmin(Fn[:, 0])], Fn[np.argmin(Fn[:, 1])]
        d = b - a
        length = np.linalg.norm(d)
        if length > 0:
            dist = np.abs(d[0] * (Fn[:, 1] - a[1]) - d[1] * (Fn[:, 0] - a[0])) / length
            return int(np.argmax(dist))
    return int(np.argmin(np.linalg.norm(Fn, axis=1)))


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
