"""Mimic joints (URDF <mimic joint multiplier offset>) as couplings: the
model's joints are the independent ones, the dynamics those of the whole
tree with each mimic following its master (bindings/python/poe/_coupled.py).

Against Pinocchio's mimic joints on a URDF with a multiplier and an offset,
and against identities: forward dynamics undoes inverse dynamics, the mass
matrix is dtau/dqdd, the Jacobian is d(pose)/dq, virtual work (tau . qd is
the tree's power). The URDF cases: chains, a master that is a fixed joint,
one the file lacks, a mimic on a fixed joint, cycles, limits narrowed by
the mimics', and export-c (problems: test_mimic_problems.py)."""
from __future__ import annotations

import warnings
from typing import Tuple

import numpy as np
import pytest

import poe
from conftest import assert_close, central_differences, import_pinocchio

INERTIA = '<inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.04"/>'


def link(name: str, mass: float = 1.0) -> str:
    return (f'<link name="{name}"><inertial><origin xyz="0.05 0.02 0.1"/><mass value="{mass}"/>'
            f'{INERTIA}</inertial></link>\n')


def joint(name: str, parent: str, child: str, extra: str = "", jtype: str = "revolute",
          axis: str = "0 1 0", xyz: str = "0 0 0.3") -> str:
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="0.1 0 0.2"/>'
            f'<axis xyz="{axis}"/><limit lower="-2" upper="2" velocity="3" effort="50"/>'
            f'{extra}</joint>\n')


def robot(*parts: str) -> str:
    return '<?xml version="1.0"?>\n<robot name="m">\n' + "".join(parts) + "</robot>\n"


# A branching tree: "b" mimics "a" (multiplier -2, offset 0.3) on another
# branch, and the prismatic "c" mimics "b" (a chain: c follows a).
TREE = robot(link("base"), link("l1"), link("l2"), link("l3"), link("l4"), link("l5"),
             joint("a", "base", "l1"),
             joint("s", "l1", "l2", axis="1 0 0"),
             joint("b", "base", "l3", '<mimic joint="a" multiplier="-2" offset="0.3"/>',
                   xyz="0.2 0 0.1"),
             joint("c", "l3", "l4", '<mimic joint="b" multiplier="0.5" offset="-0.1"/>',
                   jtype="prismatic", axis="0 0 1"),
             joint("d", "l4", "l5", axis="1 0 1"))


def states(n: int, seed: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.5, 0.5, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)


def test_the_joints_are_the_independent_ones() -> None:
    m = poe.Model.from_urdf_string(TREE)
    assert m.joint_names == ("a", "s", "d") and m.nq == 3
    assert m.tree_joint_names == ("a", "s", "b", "c", "d")
    # c = 0.5 b - 0.1 = 0.5 (-2 a + 0.3) - 0.1 = -a + 0.05
    assert m.mimic_joints["b"] == ("a", -2.0, 0.3)
    mc = m.mimic_joints["c"]
    assert mc[0] == "a" and mc[1] == pytest.approx(-1.0) and mc[2] == pytest.approx(0.05)
    Gc, b = m.coupling
    np.testing.assert_allclose(Gc, [[1, 0, 0], [0, 1, 0], [-2, 0, 0], [-1, 0, 0], [0, 0, 1]])
    np.testing.assert_allclose(b, [0, 0, 0.3, 0.05, 0])
    assert not Gc.flags.writeable and not b.flags.writeable
    assert m.joint_types == ("revolute", "revolute", "revolute")


def test_against_pinocchio_mimic_joints() -> None:
    """Pinocchio's JointModelMimic (pin.buildModelFromXML(..., mimic=True))
    for what it computes: inverse dynamics, mass matrix, gravity, poses and
    Jacobians. (Its chained mimics are not supported: "c" is dropped here.)"""
    pin = import_pinocchio()
    text = TREE.replace('<mimic joint="b" multiplier="0.5" offset="-0.1"/>', "")
    m = poe.Model.from_urdf_string(text)
    pm = pin.buildModelFromXML(text, mimic=True)
    pd = pm.createData()
    iv = np.array([pm.joints[pm.getJointId(n)].idx_v for n in m.joint_names])
    q, qd, qdd = states(m.nq, 1)
    qp, vp, ap = np.zeros(pm.nq), np.zeros(pm.nv), np.zeros(pm.nv)
    qp[iv], vp[iv], ap[iv] = q, qd, qdd
    assert_close(m.inverse_dynamics(q, qd, qdd), pin.rnea(pm, pd, qp, vp, ap)[iv], "rnea")
    M = pin.crba(pm, pd, qp)
    M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(iv, iv)]
    assert_close(m.mass_matrix(q), M, "mass matrix")
    assert_close(m.gravity_torque(q), pin.computeGeneralizedGravity(pm, pd, qp)[iv], "gravity")
    pin.computeJointJacobians(pm, pd, qp)
    pin.updateFramePlacements(pm, pd)
    for name in m.link_names:
        fid = pm.getFrameId(name, pin.BODY)
        assert_close(m.frame_pose(q, name), pd.oMf[fid].homogeneous, f"pose of {name}")
        J = np.asarray(pin.getFrameJacobian(pm, pd, fid, pin.LOCAL)).reshape(6, -1)
        assert_close(m.jacobian(q, name, frame="body"), np.vstack([J[3:], J[:3]])[:, iv],
                     f"body Jacobian of {name}")


def test_identities_of_the_reduced_dynamics() -> None:
    m = poe.Model.from_urdf_string(TREE)
    n = m.nq
    q, qd, qdd = states(n, 2)
    tau = m.inverse_dynamics(q, qd, qdd)
    assert_close(m.forward_dynamics(q, qd, tau), qdd, "forward dynamics undoes inverse", 1e-10)
    dq, dqd, dqdd = m.inverse_dynamics_derivatives(q, qd, qdd)
    assert_close(dqdd, m.mass_matrix(q), "dtau/dqdd = M", 1e-12)
    h = 1e-6
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        fd = (m.inverse_dynamics(q + e, qd, qdd) - m.inverse_dynamics(q - e, qd, qdd)) / (2 * h)
        assert_close(dq[:, j], fd, f"dtau/dq column {j} vs central differences", 1e-7)
        fd = (m.inverse_dynamics(q, qd + e, qdd) - m.inverse_dynamics(q, qd - e, qdd)) / (2 * h)
        assert_close(dqd[:, j], fd, f"dtau/dqd column {j} vs central differences", 1e-7)
        fd = (m.frame_pose(q + e, "l4") - m.frame_pose(q - e, "l4")) / (2 * h)
        J = m.jacobian(q, "l4", frame="spatial")
        H = m.frame_pose(q, "l4")
        w = fd[:3, :3] @ H[:3, :3].T  # [w] = dR/dq R^T
        assert_close(np.array([w[2, 1], w[0, 2], w[1, 0]]), J[:3, j], f"dR/dq_{j}", 1e-7)
    fq, fqd, Minv = m.forward_dynamics_derivatives(q, qd, tau)
    assert_close(Minv @ m.mass_matrix(q), np.eye(n), "Minv M = 1", 1e-10)
    assert_close(fq, central_differences(m.forward_dynamics, (q, qd, tau), 0),
                 "dqdd/dq vs central differences", 1e-6)
    assert_close(fqd, central_differences(m.forward_dynamics, (q, qd, tau), 1),
                 "dqdd/dqd vs central differences", 1e-6)
    # virtual work: the reduced torques do the tree's power
    tree = poe.Model.from_urdf_string(TREE.replace("<mimic", "<ignored"))
    Gc, b = m.coupling
    tau_tree = tree.inverse_dynamics(Gc @ q + b, Gc @ qd, Gc @ qdd)
    assert tau @ qd == pytest.approx(tau_tree @ (Gc @ qd), rel=1e-12)
    # batches and single states give the same
    Q, QD, QDD = (np.stack([x, 0.5 * x]) for x in (q, qd, qdd))
    np.testing.assert_allclose(m.inverse_dynamics(Q, QD, QDD)[0], tau, rtol=1e-14)
    assert m.forward_dynamics(Q, QD, m.inverse_dynamics(Q, QD, QDD)).shape == (2, n)
    assert m.jacobian(Q, "l5").shape == (2, 6, n)
    other = m.copy()  # its own C model, the same coupling
    np.testing.assert_array_equal(other.inverse_dynamics(q, qd, qdd), tau)
    assert other.nq == n and other.mimic_joints == m.mimic_joints
    assert repr(m) == "<poe.Model 'm' from <string>: 3 joints (and 2 mimic joints), 6 links>"


def test_limits_narrowed_by_the_mimics() -> None:
    """b = -2 a + 0.3 within [-2, 2] keeps a in [-0.85, 1.15]; c = -a + 0.05
    within [-2, 2] (no narrower); |qd_b| = 2 |qd_a| <= 3: 1.5 rad/s. The
    damping and friction of the mimics act on the master through the
    coupling: d_a + 4 d_b + 1 d_c, f_a + 2 f_b + 1 f_c."""
    dyn = '<dynamics damping="0.5" friction="0.25"/>'
    text = TREE.replace('<limit lower="-2" upper="2" velocity="3" effort="50"/>',
                        '<limit lower="-2" upper="2" velocity="3" effort="50"/>' + dyn)
    m = poe.Model.from_urdf_string(text)
    np.testing.assert_allclose(m.lower, [-0.85, -2, -2])
    np.testing.assert_allclose(m.upper, [1.15, 2, 2])
    np.testing.assert_allclose(m.velocity_limit, [1.5, 3, 3])
    np.testing.assert_allclose(m.effort_limit, [50, 50, 50])
    np.testing.assert_allclose(m.damping, [0.5 * 6, 0.5, 0.5])
    np.testing.assert_allclose(m.friction, [0.25 * 4, 0.25, 0.25])
    bad = TREE.replace('multiplier="-2" offset="0.3"', 'multiplier="1" offset="5"')
    with pytest.raises(poe.ModelError, match=r"joint 'b' mimics 'a' .*leave no position"):
        poe.Model.from_urdf_string(bad)


def test_mimic_of_a_fixed_joint_stays_at_its_offset() -> None:
    text = robot(link("base"), link("l1"), link("l2"), joint("a", "base", "l1"),
                 joint("f", "base", "l2", jtype="fixed"),
                 link("l3"), joint("b", "l2", "l3", '<mimic joint="f" offset="0.4"/>'))
    m = poe.Model.from_urdf_string(text)
    assert m.joint_names == ("a",) and m.mimic_joints == {"b": ("", 0.0, 0.4)}
    ref = poe.Model.from_urdf_string(text.replace('<mimic joint="f" offset="0.4"/>', ""))
    q = np.array([0.3])
    np.testing.assert_allclose(m.frame_pose(q, "l3"), ref.frame_pose([0.3, 0.4], "l3"))
    with pytest.raises(poe.ModelError, match=r"mimic joint 'b' stays at 3 .*outside its limits"):
        poe.Model.from_urdf_string(text.replace('offset="0.4"', 'offset="3"'))


def test_mimic_elements_that_couple_nothing() -> None:
    """On a fixed joint: ignored (it does not move). Naming a joint the URDF
    lacks: a warning, and the joint is independent."""
    fixed = robot(link("base"), link("l1"), link("l2"), joint("a", "base", "l1"),
                  joint("f", "l1", "l2", '<mimic joint="a"/>', jtype="fixed"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = poe.Model.from_urdf_string(fixed)
    assert m.joint_names == ("a",) and m.mimic_joints == {}
    dangling = robot(link("base"), link("l1"), link("l2"), joint("a", "base", "l1"),
                     joint("b", "l1", "l2", '<mimic joint="nope"/>'))
    with pytest.warns(poe.ModelWarning, match=r"line 7: joint 'b' mimics joint 'nope', which the "
                                              r"URDF does not define: read as an independent"):
        m = poe.Model.from_urdf_string(dangling)
    assert m.joint_names == ("a", "b")


@pytest.mark.parametrize("mimics,message", [
    ('<mimic joint="b"/>', r"the mimic joints form a cycle: 'a' -> 'b' -> 'a'"),
    ('<mimic/>', r"joint 'a': <mimic> has no 'joint' attribute"),
    ('<mimic joint="a"/>', r"joint 'a': mimics itself"),
    ('<mimic joint="b" multiplier="x"/>', r"joint 'a': <mimic multiplier=\"x\">: 'x' is not a "),
])
def test_bad_mimic_elements(mimics: str, message: str) -> None:
    text = robot(link("base"), link("l1"), link("l2"), joint("a", "base", "l1", mimics),
                 joint("b", "l1", "l2", '<mimic joint="a"/>'))
    with pytest.raises(poe.ModelError, match=message):
        poe.Model.from_urdf_string(text)


def test_export_c_lists_the_couplings() -> None:
    m = poe.Model.from_urdf_string(TREE)
    text = m.export_c("tree")
    assert ".n = 5," in text
    assert "Mimic joint b follows a: q = -2 q_master + 0.29999999999999999" in text
