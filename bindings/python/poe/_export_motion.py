"""A solved motion for a controller (`poe export-motion`): a C header of
its B-spline (the control points, degree, duration and joint order that
poe/bspline.h evaluates), or its samples t, q, qd, qdd, tau as CSV or as
the JSON of a ROS trajectory_msgs/JointTrajectory."""
from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

from ._export import c_comment, c_identifier, c_number, units
from ._problem import Problem
from ._result import Result

__all__ = ["FORMATS", "is_spline", "c_header", "samples", "csv_text", "json_text"]

Array = NDArray[np.float64]
FORMATS = ("c", "csv", "json")
Samples = Dict[str, Array]


def is_spline(result: Result) -> bool:
    """Whether the result's joint paths are its B-spline (not integrated
    passive joints)."""
    P = result.control_points
    if P.ndim != 2 or P.shape[1] != len(result.joint_names):
        return False
    q = result.spline().sample(result.t)[0]
    return bool(np.allclose(q, result.q, rtol=0, atol=1e-9 * max(1.0, np.abs(result.q).max())))


def _spline_only(result: Result, source: str, what: str) -> None:
    if not is_spline(result):
        raise ValueError(f"{source}: {what} needs the joints' B-spline, and this result's "
                         "joint paths are not one (integrated passive joints are not "
                         "B-splines): export its samples as csv or json, without --rate")


def c_header(result: Result, name: str, source: str) -> str:
    """The C header of the result's B-spline: NAME_DEGREE, NAME_N (joints),
    NAME_M (control points), NAME_T (the duration [s]), NAME_JOINT_NAMES (an
    initializer) and `static const poe_real NAME_P[NAME_M * NAME_N]`, row i
    the control point i of every joint, as poe_bspline_eval reads it on
    the basis poe_bspline_uniform(&b, NAME_DEGREE, NAME_M, 0, NAME_T)."""
    try:
        c_identifier(f"{name}_P")
    except ValueError:
        raise ValueError(f"--name {name!r}: not the start of a C identifier") from None
    _spline_only(result, source, "--format c")
    P = result.control_points
    m, n = P.shape
    names = [c_comment(j) for j in result.joint_names]
    width = max(len(j) for j in names)
    kinds = result.joint_types or ("",) * n
    out = [f"/* {name}: the motion of {c_comment(os.path.basename(source))}, written by poe "
           "export-motion:",
           f" * {result.status}, duration {result.duration:.6g} s, payload "
           f"{result.payload:.6g} kg" + (";" if result.problem else "."),
           *([f" * problem {c_comment(os.path.basename(result.problem))}."]
             if result.problem else []),
           " *",
           f" * The names {name}_...: DEGREE, N joints, M control points, T the duration",
           " * [s], JOINT_NAMES, and P, the control points of a clamped uniform B-spline",
           " * over [0, T], row-major: P[i * N + j] is control point i of joint j. The",
           " * motion is at rest at an end where (degree + 1) / 2 rows repeat. Joints:"]
    for j, (joint, kind) in enumerate(zip(names, kinds)):
        out.append(f" *   {j:2d}  {joint:<{width}}  [{units(kind)[0] if kind else 'rad or m'}]")
    out += [" * Evaluate it with poe/bspline.h:",
            f" *   poe_bspline_uniform(&b, {name}_DEGREE, {name}_M, 0, {name}_T);",
            f" *   poe_bspline_eval(&b, {name}_P, {name}_N, t, q, qd, qdd, NULL);",
            " * Values are exact in a double build (%.17g). */",
            f"#ifndef {name}_H_INCLUDED",
            f"#define {name}_H_INCLUDED",
            "",
            '#include "poe/config.h"',
            "",
            f"#define {name}_DEGREE {result.degree}",
            f"#define {name}_N {n}",
            f"#define {name}_M {m}",
            f"#define {name}_T ((poe_real){c_number(result.duration)})",
            f"#define {name}_JOINT_NAMES {{{', '.join(map(json.dumps, result.joint_names))}}}",
            "",
            f"static const poe_real {name}_P[{name}_M * {name}_N] = {{"]
    out += [f"    {', '.join(c_number(x) for x in row)}," for row in P]
    out += ["};", "", "#endif"]
    return "\n".join(out) + "\n"


def _times(T: float, rate: float) -> Array:
    """k / rate for k = 0, 1, ... up to T, and T itself."""
    t = np.arange(int(math.floor(T * rate * (1 + 1e-12))) + 1) / rate
    return t if T - t[-1] <= 1e-12 * max(1.0, T) else np.append(t, T)


def samples(result: Result, source: str, rate: Optional[float]) -> Samples:
    """t, q, qd, qdd, tau: the result's own samples, or (a rate [Hz]) the
    B-spline sampled at t = k / rate up to T (and T), with the torques of
    the result's problem (its payload and drive terms)."""
    if rate is None:
        return {"t": result.t, "q": result.q, "qd": result.qd, "qdd": result.qdd,
                "tau": result.tau}
    if not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"--rate {rate:g}: expected a positive number of Hz")
    _spline_only(result, source, "--rate")
    problem = _problem(result, source, "--rate (the torques at its times)")
    t = _times(result.duration, rate)
    q, qd, qdd = result.spline().sample(t)
    return {"t": t, "q": q, "qd": qd, "qdd": qdd,
            "tau": problem.playback.torque(q, qd, qdd, result.payload)}


def _problem(result: Result, source: str, why: str) -> Problem:
    """The result's problem file, found as recorded or beside the result."""
    if not result.problem:
        raise ValueError(f"{source}: {why} needs the result's problem file, which it does not "
                         "name")
    p = Path(result.problem)
    for candidate in [p] if p.is_absolute() else [p, Path(source).parent / p]:
        if candidate.is_file():
            problem = Problem.from_toml(candidate)
            if problem.model.joint_names != result.joint_names:
                raise ValueError(f"{source}: its problem file {candidate} has the joints "
                                 f"{', '.join(problem.model.joint_names)}, the result "
                                 f"{', '.join(result.joint_names)}")
            return problem
    raise ValueError(f"{source}: {why} needs the result's problem file {result.problem}, "
                     "which is not found")


def joint_types(result: Result, source: str) -> Tuple[str, ...]:
    """The result's joint types, or its problem model's (a result of an
    older poe does not record them)."""
    return result.joint_types or _problem(result, source, "the units").model.joint_types


def csv_text(s: Samples, joint_names: Tuple[str, ...], kinds: Tuple[str, ...]) -> str:
    """One row per sample: t, then q, qd, qdd and tau of every joint; a
    header row names each column and its unit, e.g. "qd.knee [rad/s]"."""
    u = [units(kind) for kind in kinds]
    head = ["t [s]"] + [f"{key}.{joint} [{unit(*ju)}]"
                        for key, unit in (("q", lambda p, v, e: p), ("qd", lambda p, v, e: v),
                                          ("qdd", lambda p, v, e: f"{p}/s^2"),
                                          ("tau", lambda p, v, e: e))
                        for joint, ju in zip(joint_names, u)]
    data = np.column_stack([s["t"], s["q"], s["qd"], s["qdd"], s["tau"]])
    out = io.StringIO()
    np.savetxt(out, data, fmt="%.17g", delimiter=",", header=",".join(head), comments="")
    return out.getvalue()


def _duration(t: float) -> Dict[str, int]:
    """builtin_interfaces/Duration: whole seconds and nanoseconds."""
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def json_text(s: Samples, joint_names: Tuple[str, ...]) -> str:
    """A trajectory_msgs/JointTrajectory as JSON: joint_names and one point
    per sample with positions, velocities, accelerations, effort and
    time_from_start {sec, nanosec}; the header's stamp zero (start now) and
    frame_id empty."""
    points: List[Dict[str, object]] = [
        {"positions": s["q"][i].tolist(), "velocities": s["qd"][i].tolist(),
         "accelerations": s["qdd"][i].tolist(), "effort": s["tau"][i].tolist(),
         "time_from_start": _duration(float(s["t"][i]))} for i in range(s["t"].size)]
    msg = {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
           "joint_names": list(joint_names), "points": points}
    return json.dumps(msg) + "\n"
