#!/usr/bin/env python3
"""Crocoddyl's box-FDDP on a minimum-effort move (run in Crocoddyl's venv).

    croc.py REQUEST.json RESULT.json

REQUEST (written by bench/anchors/run.py): urdf, locked {joint: value},
joints (the moving joints, in order), q0, q1, T, knots, weights, lower,
upper, vmax, tmax (null: unlimited), seed-free. The problem: Pinocchio's
model of the URDF with the locked joints fixed (buildReducedModel), full
actuation, RK4 steps of T / knots with the torque u constant on each; the
running cost 1/2 sum_j (w_j u_j)^2 (Crocoddyl integrates it over the step:
the effort J exactly), the joint and velocity limits as quadratic barrier
costs on the state, rest at q1 as a terminal state cost (weight
TERMINAL); the torque limits as box bounds on u (SolverBoxFDDP). Started
from the straight line at rest and its gravity torques, solved with the
barrier weights BARRIERS in turn, each from the last solution.

Before solving, one step of the action model at a random state is
checked against pin.aba (a Crocoddyl wheel built against another
Pinocchio can lose gravity silently); RESULT records that error.
RESULT: xs (knots + 1, 2 nv), us (knots, nv), cost, effort, iterations,
converged, time [s], aba_error, versions.
"""
from __future__ import annotations

import json
import sys
import time
from typing import Any, Dict

import numpy as np

import crocoddyl
import pinocchio as pin

BARRIERS = (1e4, 1e5, 1e6, 1e7)  # the limits' barrier weights, solved in turn
TERMINAL = 1e8    # weight of the rest-at-goal terminal cost
MAX_ITER = 1000   # per barrier weight


def solve(req: Dict[str, Any]) -> Dict[str, Any]:
    full = pin.buildModelFromUrdf(req["urdf"])
    qref = pin.neutral(full)
    locked = [full.getJointId(name) for name in req["locked"]]
    for name, value in req["locked"].items():
        qref[full.joints[full.getJointId(name)].idx_q] = value
    model = pin.buildReducedModel(full, locked, qref) if locked else full
    if [model.names[i] for i in range(1, model.njoints)] != req["joints"]:
        raise ValueError(f"joints {list(model.names)[1:]} are not the request's {req['joints']}")
    nq = nv = model.nv
    state = crocoddyl.StateMultibody(model)
    actuation = crocoddyl.ActuationModelFull(state)
    w = np.array(req["weights"])
    inf = 1e10
    lo = np.concatenate([np.array(req["lower"], float), -np.array(req["vmax"], float)])
    hi = np.concatenate([np.array(req["upper"], float), np.array(req["vmax"], float)])
    lo, hi = np.maximum(np.nan_to_num(lo, neginf=-inf), -inf), \
        np.minimum(np.nan_to_num(hi, posinf=inf), inf)
    xg = np.concatenate([req["q1"], np.zeros(nv)])

    def running() -> Any:
        costs = crocoddyl.CostModelSum(state, actuation.nu)
        costs.addCost("effort", crocoddyl.CostModelResidual(
            state, crocoddyl.ActivationModelWeightedQuad(w ** 2),
            crocoddyl.ResidualModelControl(state, actuation.nu)), 1.0)
        costs.addCost("limits", crocoddyl.CostModelResidual(
            state, crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(lo, hi)),
            crocoddyl.ResidualModelState(state, np.zeros(nq + nv), actuation.nu)), BARRIERS[0])
        dam = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
        return dam

    dt = req["T"] / req["knots"]
    dam = running()
    step = crocoddyl.IntegratedActionModelRK(dam, crocoddyl.RKType.four, dt)
    if req["tmax"] is not None:
        step.u_lb, step.u_ub = -np.array(req["tmax"], float), np.array(req["tmax"], float)
    terminal_costs = crocoddyl.CostModelSum(state, actuation.nu)
    terminal_costs.addCost("goal", crocoddyl.CostModelResidual(
        state, crocoddyl.ResidualModelState(state, xg, actuation.nu)), TERMINAL)
    terminal = crocoddyl.IntegratedActionModelRK(
        crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, terminal_costs),
        crocoddyl.RKType.four, 0.0)

    # one step against pin.aba
    rng = np.random.default_rng(0)
    x, u = np.concatenate([pin.randomConfiguration(model), rng.uniform(-1, 1, nv)]), \
        rng.uniform(-5, 5, nv)
    dd = dam.createData()
    dam.calc(dd, x, u)
    data = model.createData()
    aba_error = float(np.max(np.abs(dd.xout - pin.aba(model, data, x[:nq], x[nq:], u))))
    if aba_error > 1e-8:
        raise RuntimeError(f"Crocoddyl's forward dynamics differ from pin.aba by {aba_error:g}: "
                           "a Crocoddyl built against another Pinocchio")

    problem = crocoddyl.ShootingProblem(np.concatenate([req["q0"], np.zeros(nv)]),
                                        [step] * req["knots"], terminal)
    solver = crocoddyl.SolverBoxFDDP(problem)
    s = np.linspace(0, 1, req["knots"] + 1)
    s = s ** 3 * (10 - 15 * s + 6 * s ** 2)
    q0, q1 = np.array(req["q0"]), np.array(req["q1"])
    xs = [np.concatenate([q0 + si * (q1 - q0), np.zeros(nv)]) for si in s]
    us = [pin.rnea(model, data, x[:nq], np.zeros(nv), np.zeros(nv)) for x in xs[:-1]]
    t0 = time.perf_counter()
    iterations = 0
    for weight in BARRIERS:  # each from the last: the limits tighten, the basin stays
        dam.costs.costs["limits"].weight = weight
        converged = solver.solve(xs, us, MAX_ITER, iterations > 0)
        xs, us = list(solver.xs), list(solver.us)
        iterations += solver.iter
    wall = time.perf_counter() - t0
    U = np.array(solver.us)
    return {"xs": np.array(solver.xs).tolist(), "us": U.tolist(), "cost": float(solver.cost),
            "effort": float(np.sum(0.5 * (w * U) ** 2) * dt), "iterations": iterations,
            "converged": bool(converged), "time": wall, "aba_error": aba_error,
            "versions": {"crocoddyl": crocoddyl.__version__, "pinocchio": pin.__version__}}


def main() -> int:
    req = json.loads(open(sys.argv[1]).read())
    with open(sys.argv[2], "w") as f:
        json.dump(solve(req), f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
