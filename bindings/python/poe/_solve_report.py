"""What `poe solve` prints of a result's refinement levels and starts: the
levels with each change of the cost, and the spread of the starts' costs
by kind with the refined ones, short enough to read at a glance."""
from __future__ import annotations

from typing import Any, List, Optional

import numpy as np

from ._result import Result

__all__ = ["levels_table", "start_line", "starts_table"]


def levels_table(r: Result, tol: Optional[float], max_points: Optional[int]) -> List[str]:
    """The levels of a refined solve (nothing for one level)."""
    if r.levels.size < 2:
        return []
    state = "converged" if r.converged else \
        f"not converged: max_points {max_points} reached or a level failed"
    out = [f"refinement by knot insertion (tol {100 * (tol or 0):g} %): {state}",
           "  control points          cost     change   iterations     time"]
    for k, L in enumerate(r.levels):
        prev = r.levels[k - 1]["cost"] if k else np.nan
        change = f"{100 * (L['cost'] - prev) / abs(prev):+8.2f} %" if k else " " * 10
        status = "" if L["status_code"] in (0, 1) else f"   (status {L['status_code']})"
        out.append(f"  {L['control_points']:14d}  {L['cost']:12.6g}  {change}  "
                   f"{L['iterations']:11d}  {L['solve_time']:6.2f} s{status}")
    return out


def _spread(costs: Any) -> str:
    if costs.size == 0:
        return "none feasible"
    q = np.quantile(costs, [0.0, 0.5, 1.0])
    return f"best {q[0]:.6g}, median {q[1]:.6g}, worst {q[2]:.6g}"


def starts_table(r: Result, seed: int) -> List[str]:
    """The starts of a multi-start solve by kind, and the refined ones
    (nothing for one start)."""
    st = r.starts
    if st.size < 2:
        return []
    ok = st[st["feasible"]]
    out = [f"{st.size} starts (seed {seed}), {ok.size} feasible, screened at "
           f"{r.levels[0]['control_points']} control points: {_spread(ok['cost'])}",
           "  kind        starts  feasible  cost"]
    for kind in dict.fromkeys(st["kind"]):
        of = st[st["kind"] == kind]
        good = of[of["feasible"]]
        out.append(f"  {kind:10s}  {of.size:6d}  {good.size:8d}  {_spread(good['cost'])}")
    refined = st[~np.isnan(st["refined_cost"])]
    for s in refined:
        kept = "   (kept)" if s["refined_cost"] == r.cost else ""
        out.append(f"  refined: start {s['start']} ({s['kind']}) {s['cost']:.6g} -> "
                   f"{s['refined_cost']:.6g} at {s['control_points']} control points{kept}")
    return out


def start_line(record: Any, done: int, total: int) -> str:
    """One finished start (or refinement) as the solve goes."""
    out = record.refined if record.refined is not None else record.screened
    what = "refined" if record.refined is not None else "start"
    if out is None:
        return f"  {what} {record.index} ({record.kind}) [{done}/{total}]: {record.error}"
    return (f"  {what} {record.index} ({record.kind}) [{done}/{total}]: {out.status}, cost "
            f"{out.cost:.6g}, {out.iterations} iterations, {out.solve_time:.2f} s")
