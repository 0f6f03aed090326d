"""Random URDF trees for the tests, reproducible from a seed.

random_urdf(seed, joints) writes a URDF with `joints` joints hanging in a
random branching tree from a root link: revolute, continuous, prismatic and
fixed joints, origins with random xyz and rpy, axes in general directions
(some along +-x/y/z), inertials with offset, rotated centre-of-mass frames
and full inertia tensors (physical: principal moments of a solid ellipsoid),
and some massless links attached by fixed joints. Joints are written in a
shuffled document order (a parent may come after its child), so that the
loader's topological sort is exercised.

for_pinocchio(text) rewrites continuous joints as revolute joints with wide
limits: Pinocchio models a continuous joint as a 2-coordinate (cos, sin)
joint, whose dynamics in the angle are those of a revolute joint.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import List

import numpy as np


def _f(x: float) -> str:
    return "%.17g" % x


def _v(a) -> str:
    return " ".join(_f(float(x)) for x in a)


def _rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation (QR of a Gaussian matrix)."""
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q @ np.diag(np.sign(np.diag(R)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def _inertial(rng: np.random.Generator) -> str:
    m = 0.2 + 3.0 * rng.random()
    a, b, c = 0.03 + 0.2 * rng.random(3)  # semi-axes of a solid ellipsoid
    principal = m / 5 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = _rotation(rng)
    Ic = R @ np.diag(principal) @ R.T
    xyz = 0.15 * rng.standard_normal(3)
    rpy = rng.uniform(-math.pi, math.pi, 3)
    return (f'    <inertial>\n      <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n'
            f'      <mass value="{_f(m)}"/>\n'
            f'      <inertia ixx="{_f(Ic[0, 0])}" ixy="{_f(Ic[0, 1])}" ixz="{_f(Ic[0, 2])}" '
            f'iyy="{_f(Ic[1, 1])}" iyz="{_f(Ic[1, 2])}" izz="{_f(Ic[2, 2])}"/>\n'
            f'    </inertial>\n')


def random_urdf(seed: int, joints: int) -> str:
    rng = np.random.default_rng(seed)
    types = rng.choice(["revolute", "continuous", "prismatic", "fixed"], size=joints,
                       p=[0.45, 0.15, 0.2, 0.2])
    if not any(t != "fixed" for t in types):
        types[0] = "revolute"
    links: List[str] = ['  <link name="base"/>\n']
    joint_xml: List[str] = []
    for k in range(joints):
        # Parent: often the newest link (long chains), sometimes any (branches).
        if k == 0:
            parent = "base"
        elif rng.random() < 0.5:
            parent = f"link{k - 1}"
        else:
            p = int(rng.integers(-1, k))
            parent = "base" if p < 0 else f"link{p}"
        jtype = str(types[k])
        massless = jtype == "fixed" and rng.random() < 0.5
        links.append(f'  <link name="link{k}">\n' + ("" if massless else _inertial(rng))
                     + '    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>\n'
                     + '  </link>\n')
        xyz = 0.3 * rng.standard_normal(3)
        rpy = rng.uniform(-math.pi, math.pi, 3)
        if rng.random() < 0.3:
            axis = np.zeros(3)
            axis[rng.integers(3)] = rng.choice([-1.0, 1.0])
        else:
            axis = rng.standard_normal(3)
            axis /= np.linalg.norm(axis)
        body = (f'    <parent link="{parent}"/>\n    <child link="link{k}"/>\n'
                f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n')
        if jtype != "fixed":
            body += f'    <axis xyz="{_v(axis)}"/>\n'
            lo = -1.0 - 2.0 * rng.random()
            body += (f'    <limit lower="{_f(lo)}" upper="{_f(-lo)}" '
                     f'velocity="{_f(1 + rng.random())}" effort="{_f(10 + 50 * rng.random())}"/>\n'
                     f'    <dynamics damping="{_f(rng.random())}" '
                     f'friction="{_f(rng.random())}"/>\n')
        joint_xml.append(f'  <joint name="joint{k}" type="{jtype}">\n{body}  </joint>\n')
    order = rng.permutation(joints)
    return (f'<?xml version="1.0"?>\n<robot name="random{seed}">\n' + "".join(links)
            + "".join(joint_xml[i] for i in order) + "</robot>\n")


def for_pinocchio(text: str) -> str:
    root = ET.fromstring(text)
    for joint in root.findall("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit")
            limit.set("lower", "-1e6")
            limit.set("upper", "1e6")
            limit.set("velocity", limit.get("velocity", "1"))
            limit.set("effort", limit.get("effort", "1"))
    return ET.tostring(root, encoding="unicode")
