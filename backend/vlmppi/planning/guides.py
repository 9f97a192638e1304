"""Every mode's guide cost in one pass over the ensemble's batch (eq. 6-10, batched over the modes).

A mode's ``guide_cost`` scores it on its own rows, term by term as the paper writes it. Called once per
mode it pays torch's fixed cost per operation (~4 us on CPU) K times over, so the ensemble uses this
instead, built from each mode's ``guide_terms``: the terms linear in a quantity every row has (v_long,
|v|, and the lift ``guide_offset``) are one weighted sum over the whole batch with per-mode weight
tensors, and each ``RowTerm`` runs once per run of adjacent rows that share it (the two hugs, the two
||e_lat||^2 modes), on those rows only, with the modes' weights stacked. The result equals
``mode.guide_cost(...) + mode.guide_offset(...)`` row by row (tests/test_dynamics_costs.py pins it for
every registered mode, plug-ins included).
"""

from __future__ import annotations

import torch

from ..modes import GuideContext, Mode, ModeParams
from . import costs


def _runs(rows: list[int]) -> list[slice]:
    """Sorted row indices as slices of adjacent rows: [0, 1, 3] -> [0:2, 3:4]."""
    out: list[slice] = []
    for k in sorted(rows):
        if out and out[-1].stop == k:
            out[-1] = slice(out[-1].start, k + 1)
        else:
            out.append(slice(k, k + 1))
    return out


def _stack(values: list, H: int, like: torch.Tensor) -> torch.Tensor:
    """Per-row weights (floats or (H,) tensors) as one (R, 1, 1) or (R, 1, H) tensor."""
    per_step = any(isinstance(v, torch.Tensor) and v.numel() > 1 for v in values)
    shape = (1, H) if per_step else (1, 1)
    rows = [torch.as_tensor(v, dtype=like.dtype, device=like.device).reshape(-1).expand(shape[1]) for v in values]
    return torch.stack(rows).reshape(len(values), *shape).contiguous()


class EnsembleGuide:
    """J_guide (K, N, H) of K modes, row k of the batch being modes[k] with parameters params[k]."""

    def __init__(self, modes: list[Mode], params: list[ModeParams], ctx: GuideContext):
        t = ctx.t
        K, H = len(modes), t.shape[0]
        self.ctx = ctx
        self.offset = torch.zeros(K, 1, H, dtype=t.dtype, device=t.device)
        linear: dict[str, torch.Tensor] = {}
        by_term: dict = {}  # RowTerm.add -> [(row, weights)], in first-use order
        for k, (mode, p) in enumerate(zip(modes, params)):
            self.offset[k] = mode.guide_offset(p, ctx)
            terms = mode.guide_terms(p, ctx)
            for quantity, w in terms.linear.items():
                if quantity not in linear:
                    linear[quantity] = torch.zeros(K, 1, H, dtype=t.dtype, device=t.device)
                linear[quantity][k] = w
            for term in terms.rows:
                by_term.setdefault(term.add, []).append((k, term.weights))
        self.linear = [(q, w) for q, w in linear.items() if bool(w.any())]
        # each run of adjacent rows with its weights, stacked once here
        self.runs = []
        for add, items in by_term.items():
            weights_of = dict(items)
            for rows in _runs([k for k, _ in items]):
                ws = [weights_of[k] for k in range(rows.start, rows.stop)]
                if len(ws) == 1:
                    stacked = {name: float(v) if isinstance(v, int | float) else v for name, v in ws[0].items()}
                else:
                    stacked = {name: _stack([w[name] for w in ws], H, t) for name in ws[0]}
                self.runs.append((add, rows, (rows.start, rows.stop), stacked))
        self.runs.sort(key=lambda run: run[2])  # terms on the same rows next to each other: they share one view

    def __call__(self, r: costs.RolloutBatch, z_now: float) -> torch.Tensor:
        """J_guide of every row from the drone's altitude z_now; r.to_goal (goal - p) is used when given."""
        self.ctx.z_now = z_now
        J = None
        for quantity, w in self.linear:
            x = getattr(r, quantity)
            J = x * w if J is None else J.addcmul_(x, w)
        if J is None:
            J = self.offset.expand(*r.d.shape).clone()
        else:
            J += self.offset
        key = view = None
        for add, rows, rows_key, w in self.runs:
            if rows_key != key:  # one lazily sliced view of the batch per run of rows
                key, view = rows_key, r.rows(rows)
            add(J[rows], view, w, self.ctx)
        return J
