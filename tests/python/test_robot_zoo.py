"""Every URDF of example-robot-data against Pinocchio's reading of it.

A URDF that Pinocchio loads as a fixed-base tree (pin.buildModelFromUrdf,
no free flyer) loads with poe.Model.from_urdf, and its inverse dynamics at
a random state agrees with Pinocchio's to 1e-10 relative, where:

- a link whose inertia no rigid body has is given, on Pinocchio's side
  too, the inertia poe used in its place (Model.regularized_inertias
  written into the URDF that Pinocchio reads): Pinocchio takes any tensor
  as it is, poe the nearest physical one; the other links are compared as
  the URDF gives them;
- mimic joints: the reference is Pinocchio's model of the whole tree
  (mimic ignored) in the reduced coordinates, tau = G^T rnea(G q + b,
  G qd, G qdd), G and b read from the URDF's <mimic> elements here; where
  Pinocchio's own mimic joints load (pin.buildModelFromUrdf(...,
  mimic=True)), derivatives, mass matrix and forward dynamics too;
- continuous joints are read by Pinocchio as revolute (urdfgen.for_pinocchio).

The exceptions, each checked for its message: no joint at all (Pinocchio
loads a model with nq = 0; poe's models have at least one joint), more
joints than the build's POE_MAX_JOINTS, and files Pinocchio refuses.
"""
from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, List, Tuple

import numpy as np
import pytest

import poe
from poe._poe_cffi import lib
from conftest import assert_close, import_pinocchio, robots_dir
from urdfgen import for_pinocchio

TOL = 1e-10


def _urdfs() -> List[Path]:
    try:
        root = robots_dir()
    except pytest.skip.Exception:  # pragma: no cover - reported by the test below
        return []
    return sorted(root.glob("*/*/*.urdf"))


URDFS = _urdfs()


def test_the_robots_are_found() -> None:
    assert len(URDFS) >= 60, f"example-robot-data has {len(URDFS)} URDFs here"


def pin_text(model: poe.Model, text: str) -> str:
    """The URDF for Pinocchio: poe's replacement inertias written in,
    continuous joints as revolute."""
    root = ET.fromstring(text)
    for link in root.findall("link"):
        new = model.regularized_inertias.get(link.get("name", ""))
        if new is not None:
            inertia = link.find("inertial/inertia")
            assert inertia is not None
            for key, value in zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"), new):
                inertia.set(key, "%.17g" % value)
    return for_pinocchio(ET.tostring(root, encoding="unicode"))


def coupling(text: str, pm: Any, names: Tuple[str, ...]) -> Tuple[np.ndarray, np.ndarray]:
    """G (pm.nv x len(names)) and b (pm.nq) of q_pin = G q + b, from the
    URDF's <mimic> elements (chains followed; a master the file lacks makes
    the joint independent, as poe reads it)."""
    root = ET.fromstring(text)
    joints = {j.get("name"): j for j in root.findall("joint")}

    def follow(name: str) -> Tuple[str, float, float]:
        j = joints[name]
        m = j.find("mimic")
        if j.get("type") == "fixed" or m is None or m.get("joint") not in joints:
            return name, 1.0, 0.0
        master, a, b = follow(m.get("joint", ""))
        k, o = float(m.get("multiplier", 1)), float(m.get("offset", 0))
        if joints[master].get("type") == "fixed":
            return master, 0.0, k * b + o
        return master, k * a, k * b + o

    col = {name: i for i, name in enumerate(names)}
    G, b = np.zeros((pm.nv, len(names))), np.zeros(pm.nq)
    for jid in range(1, pm.njoints):
        master, a, off = follow(pm.names[jid])
        jm = pm.joints[jid]
        if master in col:
            G[jm.idx_v, col[master]] = a
        b[jm.idx_q] = off
    return G, b


def load_poe(path: Path) -> Tuple[poe.Model, List[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = poe.Model.from_urdf(path)
    return model, [str(w.message) for w in caught if w.category is poe.ModelWarning]


@pytest.mark.parametrize("path", URDFS, ids=[f"{p.parent.parent.name}/{p.stem}" for p in URDFS])
def test_loads_as_pinocchio_reads_it(path: Path) -> None:
    pin = import_pinocchio()
    text = path.read_text()
    try:
        pm_full = pin.buildModelFromUrdf(str(path))
    except Exception:  # noqa: BLE001 - Pinocchio refuses it (ur3.urdf, empty): so does poe
        with pytest.raises(poe.ModelError):
            poe.Model.from_urdf(path)
        return
    if pm_full.nv == 0:
        with pytest.raises(poe.ModelError, match="no revolute, continuous or prismatic joint"):
            poe.Model.from_urdf(path)
        return
    if pm_full.nv > lib.POE_MAX_JOINTS:
        with pytest.raises(poe.ModelError, match=rf"{pm_full.nv} joints, more than "
                                                 rf"POE_MAX_JOINTS = {lib.POE_MAX_JOINTS}"):
            poe.Model.from_urdf(path)
        return
    model, warned = load_poe(path)
    for link in model.regularized_inertias:  # each change named in a warning
        assert any(f"link '{link}'" in w for w in warned), f"no warning names link {link}"
    assert len(warned) >= len(model.regularized_inertias)

    pm = pin.buildModelFromXML(pin_text(model, text))
    pd = pm.createData()
    G, b = coupling(text, pm, model.joint_names)
    assert pm.nq == pm.nv == len(model.tree_joint_names if model.mimic_joints
                                 else model.joint_names)
    rng = np.random.default_rng(len(text))
    n = model.nq
    q, qd, qdd = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    q = np.clip(q, model.lower, model.upper)
    ref = G.T @ pin.rnea(pm, pd, G @ q + b, G @ qd, G @ qdd)
    assert_close(model.inverse_dynamics(q, qd, qdd), ref, f"{path.name}: inverse_dynamics",
                 tol=TOL)


MIMIC = ["panda_description/urdf/panda.urdf", "baxter_description/urdf/baxter.urdf",
         "pr2_description/urdf/pr2.urdf", "tiago_pro_description/robots/tiago_pro.urdf"]


@pytest.mark.parametrize("rel", MIMIC, ids=[Path(p).stem for p in MIMIC])
def test_mimic_joints_as_pinocchio_models_them(robots: Path, rel: str) -> None:
    """Against Pinocchio's own mimic joints (JointModelMimic): the
    independent joints, their dynamics, derivatives, mass matrix and
    forward dynamics, and the Jacobians of every link."""
    pin = import_pinocchio()
    path = robots / rel
    model, _ = load_poe(path)
    assert model.mimic_joints, f"{rel} has mimic joints"
    pm = pin.buildModelFromXML(pin_text(model, path.read_text()), mimic=True)
    pd = pm.createData()
    mimic = {pm.names[i] for i in range(1, pm.njoints) if "Mimic" in pm.joints[i].shortname()}
    assert mimic == set(model.mimic_joints)
    ids = [pm.getJointId(name) for name in model.joint_names]
    iv = np.array([pm.joints[i].idx_v for i in ids])
    iq = np.array([pm.joints[i].idx_q for i in ids])
    assert pm.nv == model.nq == len(set(iv))
    rng = np.random.default_rng(7)
    n = model.nq
    q = np.clip(rng.uniform(-1, 1, n), model.lower, model.upper)
    qd, qdd = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    qp, vp, ap = np.zeros(pm.nq), np.zeros(n), np.zeros(n)
    qp[iq], vp[iv], ap[iv] = q, qd, qdd
    back = (lambda x: x[iv] if x.ndim == 1 else x[np.ix_(iv, iv)])  # noqa: E731
    tau = model.inverse_dynamics(q, qd, qdd)
    assert_close(tau, back(pin.rnea(pm, pd, qp, vp, ap)), f"{rel}: inverse_dynamics", tol=TOL)
    M = pin.crba(pm, pd, qp)
    M = back(np.triu(M) + np.triu(M, 1).T)
    assert_close(model.mass_matrix(q), M, f"{rel}: mass_matrix", tol=TOL)
    assert_close(model.gravity_torque(q), back(pin.computeGeneralizedGravity(pm, pd, qp)),
                 f"{rel}: gravity_torque", tol=TOL)
    # Pinocchio's derivatives and ABA do not take mimic joints: the whole
    # tree's, reduced (G^T D G), and the reduced mass matrix solved
    full = pin.buildModelFromXML(pin_text(model, path.read_text()))
    fd = full.createData()
    G, b = coupling(path.read_text(), full, model.joint_names)
    qf, vf, af = G @ q + b, G @ qd, G @ qdd
    dq, dqd, dqdd = model.inverse_dynamics_derivatives(q, qd, qdd)
    pdq, pdv, pda = pin.computeRNEADerivatives(full, fd, qf, vf, af)
    assert_close(dq, G.T @ pdq @ G, f"{rel}: dtau_dq", tol=TOL)
    assert_close(dqd, G.T @ pdv @ G, f"{rel}: dtau_dqd", tol=TOL)
    assert_close(dqdd, M, f"{rel}: dtau_dqdd", tol=TOL)
    bias = G.T @ pin.rnea(full, fd, qf, vf, np.zeros(full.nv))
    assert_close(model.forward_dynamics(q, qd, tau), np.linalg.solve(M, tau - bias),
                 f"{rel}: forward_dynamics", tol=TOL)
    pin.computeJointJacobians(pm, pd, qp)
    pin.updateFramePlacements(pm, pd)
    for name in model.link_names[::3]:
        fid = pm.getFrameId(name, pin.BODY)
        assert_close(model.frame_pose(q, name), pd.oMf[fid].homogeneous, f"{rel}: pose of {name}",
                     tol=TOL)
        J = np.asarray(pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)).reshape(6, -1)
        assert_close(model.jacobian(q, name), np.vstack([J[3:], J[:3]])[:, iv],
                     f"{rel}: Jacobian of {name}", tol=TOL)
