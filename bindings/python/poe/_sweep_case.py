"""One case of a sweep, solved in a worker process (never raising: a
failure is the case's row), warm-started from its neighbour's solution."""
from __future__ import annotations

import os
import socket
import time
from typing import Any, Dict

import numpy as np

from ._backends import local_spec
from ._errors import ProblemError
from ._problem import Problem
from ._warm import shifted_control_points, within_limits

__all__ = ["complete_row", "solve_case"]


def solve_case(task: Dict[str, Any]) -> Dict[str, Any]:
    """Solves one case; never raises: a failure is a row with status
    'error' and the message. Returns {'row': dict, 'result': Result|None}.
    (The environment variable POE_SWEEP_CRASH_CASES, a comma-separated list
    of case numbers, kills the worker on those: the tests' lost worker.)"""
    t0 = time.perf_counter()
    row: Dict[str, Any] = {"case": task["case"], "params": task["params"],
                           "worker": f"{socket.gethostname()}:{os.getpid()}",
                           "warm_start": task["warm_kind"], "warm_case": -1,
                           "warm_distance": None, "error": ""}
    result = None
    if str(task["case"]) in os.environ.get("POE_SWEEP_CRASH_CASES", "").split(","):
        os._exit(70)  # fault injection for the tests: this worker dies on this case
    try:
        spec = local_spec(task["spec"], task["files"])
        problem = Problem.from_dict(spec, ".", task["source"])
        warm = task.get("warm")
        if warm is not None:
            P = within_limits(shifted_control_points(np.asarray(warm["control_points"]),
                                                     problem.q_start, problem.q_end, spec,
                                                     problem.degree), spec, problem.degree,
                              problem.model.lower, problem.model.upper)
            spec.setdefault("initial", {})["control_points"] = P.tolist()
            try:
                problem = Problem.from_dict(spec, ".", task["source"])
                row.update(warm_start="neighbour", warm_case=warm["case"],
                           warm_distance=warm["distance"])
            except ProblemError as e:  # e.g. another control point count: start cold
                row["warm_start"] = "none"
                row["error"] = f"warm start from case {warm['case']} not usable: {e}"
                spec.pop("initial")
        result = problem.solve(rate=task["rate"], workers=1)  # the sweep runs in parallel
        result.problem = task["problem_file"]
        row.update(status=result.status, status_code=int(result.status_code),
                   success=bool(result.success), cost=float(result.cost),
                   effort=float(result.effort), initial_cost=float(result.initial_cost),
                   iterations=int(result.iterations), solve_time=float(result.solve_time),
                   violation=float(result.violation), duration=float(result.duration),
                   payload=float(result.payload), control_points=result.control_points.tolist(),
                   q_start=problem.q_start.tolist(), q_end=problem.q_end.tolist())
    except Exception as e:  # noqa: BLE001 - one case's failure is its row
        row.update(status="error", error=f"{type(e).__name__}: {e}")
    row["wall_time"] = time.perf_counter() - t0
    return {"row": complete_row(row), "result": result}


_ROW_DEFAULTS: Dict[str, Any] = {
    "status": "error", "status_code": -1000, "success": False, "cost": None, "effort": None,
    "initial_cost": None, "iterations": None, "solve_time": None, "violation": None,
    "duration": None, "payload": None, "control_points": None, "q_start": None, "q_end": None,
    "wall_time": None}


def complete_row(row: Dict[str, Any]) -> Dict[str, Any]:
    """The row with every column of the data set (None where it has none)."""
    for k, v in _ROW_DEFAULTS.items():
        row.setdefault(k, v)
    return row
