"""Closed loops (poe.Loop, Model.loop_error, loop_jacobian, close_loops,
constrained_forward_dynamics) against Pinocchio on real closed chains: a
four-bar, a five-bar parallel robot, the rising camel and two UR5-class arms
holding a box (data/models, tools/make_models.py). Pinocchio's
constraintDynamics with RigidConstraintModel (CONTACT_3D for a revolute
cut, CONTACT_6D for a weld; planar welds as CONTACT_6D, whose rows out of
the plane are redundant, which its proximal solver handles) gives the
accelerations and the cut wrenches; its frame placements and Jacobians the
closure error and the loops' Jacobian."""
from __future__ import annotations

from pathlib import Path
from typing import Any, List, NamedTuple

import numpy as np
import pytest

import poe
from conftest import PinRef, assert_close, import_pinocchio

MODELS = Path(__file__).resolve().parents[2] / "data" / "models"


class Chain(NamedTuple):
    model: poe.Model
    ref: PinRef
    loops: List[poe.Loop]
    q0: np.ndarray  # near a closed configuration


CHAINS = {
    "fourbar": ("fourbar.urdf", [poe.Loop(("coupler_end", "rocker_end"), "xz", "")],
                [0.5, -1.0, -1.8]),
    "fivebar": ("fivebar.urdf", [poe.Loop(("tool", "b_tip"), "xz", "y")],
                [0.3, -0.6, 0.0, -0.3, 0.6]),
    "camel": ("camel.urdf", [poe.Loop(("object_grasp_b", "b_hand"), "xz", "y")],
              [-0.2, 1.6, -1.4, 0.2, -1.6, 1.4]),
    "dual_arm": ("dual_arm.urdf", [poe.Loop(("box_grasp_b", "b_tool"))],
                 [0, -1.0, 1.0, -1.5, -1.57, 0, 0, -1.0, 1.0, -1.5, -1.57, 0]),
}


@pytest.fixture(scope="module", params=sorted(CHAINS))
def chain(request: Any) -> Chain:
    urdf, loops, q0 = CHAINS[request.param]
    pin = import_pinocchio()
    model = poe.Model.from_urdf(MODELS / urdf)
    return Chain(model, PinRef(model, pin.buildModelFromUrdf(str(MODELS / urdf))), loops,
                 np.array(q0, dtype=float))


def closed_states(c: Chain, count: int = 3) -> List[tuple]:
    """Closed configurations near q0, velocities in the loops' null space."""
    rng = np.random.default_rng(7)
    out = []
    for _ in range(count):
        q = c.model.close_loops(c.q0 + 0.1 * rng.standard_normal(c.model.nq), c.loops)
        J = c.model.loop_jacobian(q, c.loops).reshape(-1, c.model.nq)
        _, s, Vt = np.linalg.svd(J)
        null = Vt[int(np.sum(s > 1e-9)):].T
        out.append((q, null @ rng.standard_normal(null.shape[1]),
                    3 * rng.standard_normal(c.model.nq)))
    return out


def pin_constraints(c: Chain) -> tuple:
    pin = c.ref.pin
    pm = c.ref.model
    models = []
    for loop in c.loops:
        fa, fb = (pm.frames[pm.getFrameId(name)] for name in loop.frames)
        kind = pin.ContactType.CONTACT_6D if loop.rotation_axes else pin.ContactType.CONTACT_3D
        models.append(pin.RigidConstraintModel(kind, pm, fa.parentJoint, fa.placement,
                                               fb.parentJoint, fb.placement,
                                               pin.ReferenceFrame.LOCAL))
    models = pin.StdVec_RigidConstraintModel(models)
    return models, pin.StdVec_RigidConstraintData([m.createData() for m in models])


def test_constrained_forward_dynamics_matches_pinocchio(chain: Chain) -> None:
    pin, pm = chain.ref.pin, chain.ref.model
    cms, cds = pin_constraints(chain)
    data = pm.createData()
    pin.initConstraintDynamics(pm, data, cms, cds)
    prox = pin.ProximalSettings(1e-14, 1e-10, 200)
    for q, qd, tau in closed_states(chain):
        qdd, w = chain.model.constrained_forward_dynamics(q, qd, tau, chain.loops)
        ddq = pin.constraintDynamics(pm, data, chain.ref.q(q), chain.ref.v(qd), chain.ref.v(tau),
                                     cms, cds, prox)
        assert_close(qdd, chain.ref.back(ddq), "qdd vs pin.constraintDynamics")
        # Pinocchio's lambda: the force (and moment) on joint1's frame, in its axes
        pin.framesForwardKinematics(pm, data, chain.ref.q(q))
        k, want = 0, []
        for loop, cm in zip(chain.loops, cms):
            R = data.oMf[pm.getFrameId(loop.frames[0])].rotation
            size = 6 if cm.type == pin.ContactType.CONTACT_6D else 3
            lam = np.r_[data.lambda_c[k:k + size], np.zeros(6 - size)]
            want.append(np.r_[R @ lam[:3], R @ lam[3:]])
            k += size
        assert_close(w, np.array(want), "cut wrenches vs Pinocchio's lambda_c")
        # the torques from the wrenches: tau = RNEA_pin(q, qd, qdd) + J_c^T w
        rnea = chain.ref.back(pin.rnea(pm, pm.createData(), chain.ref.q(q), chain.ref.v(qd),
                                       chain.ref.v(qdd)))
        Jc = chain.model.loop_jacobian(q, chain.loops)
        assert_close(rnea + np.einsum("lcn,lc->n", Jc, w), tau, "RNEA_pin + J_c^T w = tau")


def test_closure_error_and_jacobian_match_pinocchio(chain: Chain) -> None:
    pin, pm = chain.ref.pin, chain.ref.model
    data = pm.createData()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = chain.q0 + 0.3 * rng.standard_normal(chain.model.nq)  # open
        pin.computeJointJacobians(pm, data, chain.ref.q(q))
        pin.framesForwardKinematics(pm, data, chain.ref.q(q))
        e = chain.model.loop_error(q, chain.loops)
        J = chain.model.loop_jacobian(q, chain.loops)
        for l, loop in enumerate(chain.loops):
            ia, ib = (pm.getFrameId(name) for name in loop.frames)
            A, B = data.oMf[ia], data.oMf[ib]
            held = loop.held()
            full = np.r_[B.translation - A.translation, pin.log3(B.rotation @ A.rotation.T)]
            assert_close(e[l], np.where(held, full, 0.0), f"closure error of {loop.label()}")
            Jab = [pin.getFrameJacobian(pm, data, i, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                   for i in (ia, ib)]
            want = (Jab[1] - Jab[0])[:, chain.ref.iv]
            assert_close(J[l], np.where(held[:, None], want, 0.0), f"J_c of {loop.label()}")


def test_batches_are_the_single_calls(chain: Chain) -> None:
    states = closed_states(chain, 4)
    q, qd, tau = (np.array(x) for x in zip(*states))
    qdd, w = chain.model.constrained_forward_dynamics(q, qd, tau, chain.loops, 2.0, 3.0)
    assert qdd.shape == q.shape and w.shape == (4, len(chain.loops), 6)
    for k, (qk, qdk, tk) in enumerate(states):
        one = chain.model.constrained_forward_dynamics(qk, qdk, tk, chain.loops, 2.0, 3.0)
        assert_close(qdd[k], one[0], "batch qdd row")
        assert_close(w[k], one[1], "batch wrench row")
    assert chain.model.loop_error(q, chain.loops).shape == (4, len(chain.loops), 6)
    assert chain.model.loop_jacobian(q, chain.loops).shape == (4, len(chain.loops), 6,
                                                                chain.model.nq)


def test_bad_loops_are_refused() -> None:
    model = poe.Model.from_urdf(MODELS / "fourbar.urdf")
    q, z = np.array([0.5, -1.0, -1.8]), np.zeros(3)
    with pytest.raises(KeyError, match="loop coupler_end - nowhere: no link named 'nowhere'"):
        model.loop_error(q, [poe.Loop(("coupler_end", "nowhere"))])
    with pytest.raises(ValueError, match="axes: 'xw', expected distinct letters"):
        model.loop_error(q, [poe.Loop(("coupler_end", "rocker_end"), "xw")])
    with pytest.raises(ValueError, match="holds nothing"):
        model.loop_error(q, [poe.Loop(("coupler_end", "rocker_end"), "", "")])
    with pytest.raises(ValueError, match="not a rigid motion"):
        model.loop_error(q, [poe.Loop(("coupler_end", "rocker_end"),
                                      placements=(2 * np.eye(4), None))])
    planar_weld = [poe.Loop(("coupler_end", "rocker_end"), "xyz", "")]  # y: no joint moves it
    q = model.close_loops(q, [poe.Loop(("coupler_end", "rocker_end"), "xz", "")])
    with pytest.raises(poe.ModelError, match="redundant"):
        model.constrained_forward_dynamics(q, z, z, planar_weld)
    loop = [poe.Loop(("coupler_end", "rocker_end"), "xz", "")]
    with pytest.raises(ValueError, match=r"qd\[1\] is not finite"):
        model.constrained_forward_dynamics(q, [0, np.nan, 0], z, loop)
    with pytest.raises(ValueError, match="alpha = -1"):
        model.constrained_forward_dynamics(q, z, z, loop, alpha=-1)
    with pytest.raises(ValueError, match=r"tau: shape \(2,\)"):
        model.constrained_forward_dynamics(q, z, z[:2], loop)
    far = [poe.Loop(("coupler_end", "rocker_end"), "xz", "",
                    placements=(None, np.array([[1, 0, 0, 5.0], [0, 1, 0, 0], [0, 0, 1, 0],
                                                [0, 0, 0, 1]])))]
    with pytest.raises(ValueError, match="loop coupler_end - rocker_end does not close .* a gap"):
        model.close_loops(q, far)
