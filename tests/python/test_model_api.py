"""Model's kinematic and dynamic queries beyond RNEA against Pinocchio:
inverse dynamics with external wrenches (pin.rnea with fext), frame
velocities (pin.getFrameVelocity in its three reference frames), the centre
of mass and its Jacobian (pin.centerOfMass, pin.jacobianCenterOfMass), on
UR5, Panda (prismatic fingers, links on fixed joints) and its mimic form,
batched and single; and values read from a Model that never change."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Tuple

import numpy as np
import pytest

import poe
from conftest import assert_close, import_pinocchio

ROBOTS = ["ur_description/urdf/ur5_robot.urdf", "panda_description/urdf/panda.urdf"]


def setup(robots: Path, rel: str, mimic: bool = False) -> Tuple[poe.Model, Any, Any, Any]:
    """poe's model, Pinocchio's (mimic joints as its JointModelMimic when
    `mimic`, else removed on both sides), its data and the index map."""
    pin = import_pinocchio()
    text = (robots / rel).read_text()
    if not mimic:
        text = text.replace('<mimic joint="panda_finger_joint1"/>', "")
    model = poe.Model.from_urdf_string(text, rel)
    pm = pin.buildModelFromXML(text, mimic=mimic)
    iv = np.array([pm.joints[pm.getJointId(n)].idx_v for n in model.joint_names])
    assert len(iv) == pm.nv == pm.nq
    return model, pm, pm.createData(), iv


def state(n: int, seed: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)


@pytest.mark.parametrize("rel", ROBOTS, ids=["ur5", "panda"])
def test_inverse_dynamics_with_external_wrenches(robots: Path, rel: str) -> None:
    """Wrenches on links of joints and on links fixed to them (tool0,
    panda_hand), in each link's frame, against pin.rnea's fext: per joint,
    in the joint's frame (the frame's wrench moved there by jMf.act)."""
    pin = import_pinocchio()
    model, pm, pd, iv = setup(robots, rel)
    q, qd, qdd = state(model.nq, 3)
    rng = np.random.default_rng(4)
    names = model.link_names
    links = [names[2], names[-1], names[len(names) // 2]]
    fext = {name: rng.uniform(-5, 5, 6) for name in links}
    forces = [pin.Force.Zero() for _ in range(pm.njoints)]
    for name, w in fext.items():
        frame = pm.frames[pm.getFrameId(name, pin.BODY)]
        F = frame.placement.act(pin.Force(w[3:], w[:3]))  # (f, n) in the joint's frame
        forces[frame.parentJoint] = forces[frame.parentJoint] + F
    qp, vp, ap = np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(pm.nv)
    qp[iv], vp[iv], ap[iv] = q, qd, qdd
    ref = pin.rnea(pm, pd, qp, vp, ap, pin.StdVec_Force(forces))
    tau = model.inverse_dynamics(q, qd, qdd, fext=fext)
    assert_close(tau, ref[iv], f"{rel}: inverse_dynamics with fext")
    assert np.max(np.abs(tau - model.inverse_dynamics(q, qd, qdd))) > 1e-3  # the wrenches act
    # batched: per-state wrenches and one wrench for all states
    Q, QD, QDD = (np.stack([x, -x]) for x in (q, qd, qdd))
    batch = {name: np.stack([w, 2 * w]) for name, w in fext.items()}
    out = model.inverse_dynamics(Q, QD, QDD, fext=batch)
    assert_close(out[0], tau, "batch row 0")
    assert_close(out[1], model.inverse_dynamics(-q, -qd, -qdd, fext={k: 2 * w for k, w in
                                                                  fext.items()}), "batch row 1")
    assert model.inverse_dynamics(Q, QD, QDD, fext=fext).shape == (2, model.nq)
    # a wrench on the base moves nothing
    base = {model.link_names[0]: np.ones(6)}
    assert_close(model.inverse_dynamics(q, qd, qdd, fext=base),
                 model.inverse_dynamics(q, qd, qdd), "wrench on the base")


def test_external_wrench_errors(ur5: poe.Model) -> None:
    z = np.zeros(6)
    with pytest.raises(KeyError, match="no link named 'nope'"):
        ur5.inverse_dynamics(z, z, z, fext={"nope": z})
    with pytest.raises(ValueError, match=r"fext\['tool0'\]: shape \(5,\), expected \(6,\)"):
        ur5.inverse_dynamics(z, z, z, fext={"tool0": np.zeros(5)})
    with pytest.raises(ValueError, match=r"fext\['tool0'\]: not finite"):
        ur5.inverse_dynamics(z, z, z, fext={"tool0": [0, 0, np.nan, 0, 0, 0]})
    with pytest.raises(ValueError, match=r"fext: list, expected a dict"):
        ur5.inverse_dynamics(z, z, z, fext=[z])  # type: ignore[arg-type]


@pytest.mark.parametrize("rel,mimic", [(ROBOTS[0], False), (ROBOTS[1], False), (ROBOTS[1], True)],
                         ids=["ur5", "panda", "panda-mimic"])
def test_frame_velocity_and_center_of_mass(robots: Path, rel: str, mimic: bool) -> None:
    pin = import_pinocchio()
    model, pm, pd, iv = setup(robots, rel, mimic)
    q, qd, _ = state(model.nq, 5)
    qp, vp = np.zeros(pm.nq), np.zeros(pm.nv)
    qp[iv], vp[iv] = q, qd
    pin.forwardKinematics(pm, pd, qp, vp)
    pin.updateFramePlacements(pm, pd)
    for name in model.link_names:
        fid = pm.getFrameId(name, pin.BODY)
        for frame, ref in (("world", pin.LOCAL_WORLD_ALIGNED), ("body", pin.LOCAL),
                           ("spatial", pin.WORLD)):
            V = pin.getFrameVelocity(pm, pd, fid, ref)
            assert_close(model.frame_velocity(q, qd, name, frame),
                         np.concatenate([V.angular, V.linear]),
                         f"{rel}: {frame} velocity of {name}")
    assert_close(model.center_of_mass(q), pin.centerOfMass(pm, pd, qp), f"{rel}: centre of mass")
    Jc = pin.jacobianCenterOfMass(pm, pd, qp)
    assert_close(model.center_of_mass_jacobian(q), Jc[:, iv], f"{rel}: centre of mass Jacobian")
    Q, QD = np.stack([q, 0.5 * q]), np.stack([qd, qd])
    assert_close(model.center_of_mass(Q)[1], model.center_of_mass(0.5 * q), "batched com")
    assert model.center_of_mass_jacobian(Q).shape == (2, 3, model.nq)
    assert_close(model.frame_velocity(Q, QD, model.link_names[-1])[0],
                 model.frame_velocity(q, qd, model.link_names[-1]), "batched velocity")
    assert_close(model.frame_velocity(Q, qd, model.link_names[-1])[1],  # (n,) broadcast
                 model.frame_velocity(0.5 * q, qd, model.link_names[-1]), "broadcast velocity")


def test_center_of_mass_of_a_massless_model() -> None:
    text = re.sub(r"<inertial>.*?</inertial>", "", poe.examples.TWO_LINK_URDF, flags=re.S)
    assert "<inertial>" not in text
    m = poe.Model.from_urdf_string(text)
    with pytest.raises(poe.ModelError, match="have no mass"):
        m.center_of_mass(np.zeros(2))


def test_values_read_from_a_model_do_not_change(ur5: poe.Model) -> None:
    """What a property returns is a value: a later change of the model does
    not reach it, and it cannot be written."""
    model = ur5.copy()
    g = model.gravity
    lower = model.lower
    model.gravity = [1.0, 2.0, 3.0]
    np.testing.assert_array_equal(g, [0, 0, -9.81])
    np.testing.assert_array_equal(model.gravity, [1, 2, 3])
    for value in (g, lower, model.upper, model.velocity_limit, model.effort_limit,
                  model.damping, model.friction):
        with pytest.raises(ValueError, match="read-only"):
            value[0] = 0.0
    assert model.regularized_inertias == {} and model.mimic_joints == {}
