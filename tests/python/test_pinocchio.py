"""Model.from_urdf against Pinocchio's own URDF loader and algorithms.

Real URDFs from example-robot-data and random URDF trees (urdfgen.py, up to
40 joints): inverse dynamics, its three derivative matrices, the mass
matrix, forward dynamics, gravity torque, the pose of every URDF link (those
attached by fixed joints included, through Pinocchio's frames) and the
Jacobians of every link in the three frames, mapped by joint and link name,
at TOL (1e-9 relative to the magnitude of the reference).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import poe
from conftest import PinRef, assert_close, import_pinocchio, pin_from_urdf, pin_from_urdf_string
from urdfgen import for_pinocchio, random_urdf

STATES = 3


def compare(model: poe.Model, ref: PinRef, seed: int, states: int = STATES,
            jacobians: bool = True, massless: bool = False) -> None:
    """massless: the model has joints that move no mass, so that forward
    dynamics is undefined (Pinocchio returns NaN; poe raises ModelError)."""
    pin, pm, pd = ref.pin, ref.model, ref.data
    assert_close(model.gravity, pm.gravity.linear, "gravity")
    rng = np.random.default_rng(seed)
    n = model.nq
    for s in range(states):
        q = rng.uniform(-np.pi, np.pi, n)
        qd, qdd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        qp, vp, ap = ref.q(q), ref.v(qd), ref.v(qdd)
        at = f"{model.name}, state {s}"

        tau = model.inverse_dynamics(q, qd, qdd)
        assert_close(tau, ref.back(pin.rnea(pm, pd, qp, vp, ap)), f"{at}: inverse_dynamics")
        dq, dqd, dqdd = model.inverse_dynamics_derivatives(q, qd, qdd)
        pdq, pdv, pda = pin.computeRNEADerivatives(pm, pd, qp, vp, ap)
        assert_close(dq, ref.back(pdq), f"{at}: dtau_dq")
        assert_close(dqd, ref.back(pdv), f"{at}: dtau_dqd")
        assert_close(dqdd, ref.back(ref.symmetric(pda)), f"{at}: dtau_dqdd")
        M = ref.back(ref.symmetric(pin.crba(pm, pd, qp)))
        assert_close(model.mass_matrix(q), M, f"{at}: mass_matrix")
        if massless:
            with pytest.raises(poe.ModelError, match="joints carrying no mass"):
                model.forward_dynamics(q, qd, tau)
        else:
            assert_close(model.forward_dynamics(q, qd, tau),
                         ref.back(pin.aba(pm, pd, qp, vp, ref.v(tau))),
                         f"{at}: forward_dynamics")
            fq, fv, fM = model.forward_dynamics_derivatives(q, qd, tau)
            pq, pv, pM = pin.computeABADerivatives(pm, pd, qp, vp, ref.v(tau))
            assert_close(fq, ref.back(pq), f"{at}: dqdd_dq")
            assert_close(fv, ref.back(pv), f"{at}: dqdd_dqd")
            assert_close(fM, ref.back(ref.symmetric(pM)), f"{at}: Minv")
        assert_close(model.gravity_torque(q), ref.back(pin.computeGeneralizedGravity(pm, pd, qp)),
                     f"{at}: gravity_torque")

        pin.forwardKinematics(pm, pd, qp)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, qp)
        for name in model.link_names:
            fid = pm.getFrameId(name, pin.BODY)
            assert fid < len(pm.frames), f"Pinocchio has no frame for link {name}"
            assert_close(model.frame_pose(q, name), pd.oMf[fid].homogeneous,
                         f"{at}: pose of link {name}")
            if not jacobians:
                continue
            for frame, pin_frame in (("world", pin.LOCAL_WORLD_ALIGNED), ("body", pin.LOCAL),
                                     ("spatial", pin.WORLD)):
                J = ref.jacobian_back(pin.getFrameJacobian(pm, pd, fid, pin_frame))
                assert_close(model.jacobian(q, name, frame=frame), J,
                             f"{at}: {frame} Jacobian of link {name}")
            # A point off the frame origin: v_p = v_o + w x (R p).
            p = rng.standard_normal(3) * 0.2
            J = ref.jacobian_back(pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED))
            r = pd.oMf[fid].rotation @ p
            J[3:] -= np.cross(r, J[:3].T).T
            assert_close(model.jacobian(q, name, point=p), J,
                         f"{at}: world Jacobian of a point on link {name}")


REAL = [
    # (URDF under robots/, seed, massless); Pinocchio reads continuous joints as revolute
    # (their <mimic> elements removed: every joint independent)
    ("ur_description/urdf/ur5_robot.urdf", 1, False),
    ("panda_description/urdf/panda.urdf", 2, False),       # prismatic fingers, fixed hand frames
    ("talos_data/robots/talos_reduced.urdf", 3, False),    # humanoid, 32 joints, 60 links
    ("romeo_description/urdf/romeo.urdf", 4, True),        # humanoid, 55 joints, massless fingers
    ("baxter_description/urdf/baxter.urdf", 5, False),     # two arms, prismatic grippers
    ("kinova_description/robots/kinova.urdf", 6, False),   # continuous joints
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", 7, False),
]


def without_mimic(text: str) -> str:
    """The URDF with its <mimic> elements removed: every joint independent
    (the couplings are test_robot_zoo.py's)."""
    return re.sub(r"<mimic\b[^>]*/>", "", text)


@pytest.mark.parametrize("path,seed,massless", REAL, ids=[Path(p).stem for p, _, _ in REAL])
def test_real_urdf_matches_pinocchio(robots: Path, path: str, seed: int, massless: bool) -> None:
    urdf = robots / path
    text = urdf.read_text()
    if "<mimic" in text:
        text = without_mimic(text)
        model = poe.Model.from_urdf_string(text, str(urdf))
    else:
        model = poe.Model.from_urdf(urdf)
    if "continuous" in model.joint_types or "<mimic" in urdf.read_text():
        ref = PinRef(model, pin_from_urdf_string(for_pinocchio(text)))
    else:
        ref = PinRef(model, pin_from_urdf(urdf))
    compare(model, ref, seed, jacobians=model.nq <= 32, massless=massless)


RANDOM = [(seed, joints) for seed, joints in
          [(10, 1), (11, 2), (12, 3), (13, 5), (14, 8), (15, 12), (16, 17), (17, 23), (18, 30),
           (19, 36), (20, 40), (21, 40)]]


@pytest.mark.parametrize("seed,joints", RANDOM, ids=[f"seed{s}-{j}joints" for s, j in RANDOM])
def test_random_urdf_matches_pinocchio(seed: int, joints: int) -> None:
    text = random_urdf(seed, joints)
    model = poe.Model.from_urdf_string(text)
    assert len(model.link_names) == joints + 1
    ref = PinRef(model, pin_from_urdf_string(for_pinocchio(text)))
    compare(model, ref, seed)


def test_joint_order_is_depth_first_in_document_order() -> None:
    """DOF order: every joint after its parent; here it also equals Pinocchio's."""
    pin = import_pinocchio()
    for seed, joints in RANDOM:
        model = poe.Model.from_urdf_string(random_urdf(seed, joints))
        pm = pin.buildModelFromXML(for_pinocchio(random_urdf(seed, joints)))
        parent_of = {pm.names[i]: pm.names[pm.parents[i]] for i in range(1, pm.njoints)}
        seen = {"universe"}
        for name in model.joint_names:
            assert parent_of[name] in seen, f"{name} comes before its parent joint"
            seen.add(name)


def test_gravity_setter_matches_pinocchio(robots: Path) -> None:
    pin = import_pinocchio()
    urdf = robots / "ur_description/urdf/ur5_robot.urdf"
    model = poe.Model.from_urdf(urdf)
    ref = PinRef(model, pin_from_urdf(urdf))
    g = np.array([1.5, -2.0, -9.0])
    model.gravity = g
    ref.model.gravity = pin.Motion(g, np.zeros(3))
    ref.data = ref.model.createData()
    compare(model, ref, 99, states=1, jacobians=False)
