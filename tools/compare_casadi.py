#!/usr/bin/env python3
"""poe's optimal motions against CasADi + Ipopt: a known optimum.

A planar 2R arm (two links about y, gravity on) swings rest to rest between
two configurations in a fixed time T with the least effort
J = integral over [0, T] of 1/2 |tau|^2 dt. Three solutions:

  poe       poe.Problem (B-spline paths, cubic, m control points; libpoe's
            RNEA and exact gradients, Ipopt with poe's default Hessian:
            Newton's here, the problem having bounds only);
  spline    CasADi + Ipopt on the same finite-dimensional problem: the
            interior control points of the same clamped uniform cubic
            B-spline as decision variables, the same rest conditions, J by the
            same Gauss-Legendre rule (8 points per knot span), the torques
            from the closed-form 2R equations of motion below; solved with the
            exact Hessian, and (for the iteration counts) with poe's L-BFGS
            options;
  colloc    CasADi + Ipopt on the infinite-dimensional problem, discretized
            by Hermite-Simpson direct collocation on N intervals (states q,
            qd, controls tau, forward dynamics from the same closed form),
            each grid started from the coarser one's solution: the values
            converge (O(1/N^4)) to the optimum J*, estimated by Richardson
            extrapolation of the two finest grids. The problem is not convex
            (other local optima exist): multistarts from random guesses check
            that J* is the lowest optimum they find.

Nothing on the CasADi side calls poe: the B-spline basis (Cox-de Boor), the
quadrature rule (numpy's leggauss), the URDF reader and the dynamics are
this file's. poe is used only to solve its own problem, and (as a check of
the closed form, printed) for its inverse dynamics at random states.

The claims the table shows (and tests/python/test_casadi.py asserts at a
smaller size):
  1. for every m, poe's optimum equals the spline optimum to 1e-6 relative,
     and poe's is no worse (J_poe <= J_spline (1 + 1e-6));
  2. poe's optimum decreases as m grows toward J*, stays above it, and its
     trajectory approaches the collocation one.
The iteration columns show the price of the L-BFGS Hessian as m grows (CasADi
with poe's L-BFGS options) against the exact Hessian (CasADi's, and poe's
Newton Hessian, libpoe/opt/hessian.c).

The library half of this file (URDF reader, RNEA in CasADi symbols, the
B-spline NLP of a poe problem file) is also what bench/solve.py times.

    python3 -m tools.compare_casadi             # the full tables (~20 s)
    python3 -m tools.compare_casadi --quick     # the test's size (~1 s)
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

try:
    import casadi as ca
except ImportError:  # pragma: no cover - reported by main() and the test
    ca = None

ROOT = Path(__file__).resolve().parent.parent

# ---------------------------------------------------------------- B-splines


def clamped_uniform_knots(degree: int, m: int) -> np.ndarray:
    """The m + degree + 1 knots of the clamped uniform basis on [0, 1]."""
    inner = np.arange(1, m - degree) / (m - degree)
    return np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)])


def bspline_basis(knots: np.ndarray, degree: int, s: float, ders: int = 2) -> np.ndarray:
    """(ders + 1, m): the basis functions and their derivatives in s at s
    (Cox-de Boor; at the end of the domain, the last nonempty span)."""
    m = len(knots) - degree - 1
    hi = np.searchsorted(knots, s, side="right") - 1
    span = min(max(hi, degree), m - 1)
    while span > degree and knots[span] == knots[span + 1]:
        span -= 1

    def basis(p: int) -> np.ndarray:
        """The m + degree - p functions of degree p at s on this span."""
        count = len(knots) - p - 1
        N = np.zeros(count)
        if p == 0:
            N[span] = 1.0
            return N
        lower = basis(p - 1)
        for i in range(count):
            a = knots[i + p] - knots[i]
            b = knots[i + p + 1] - knots[i + 1]
            left = (s - knots[i]) / a * lower[i] if a > 0 else 0.0
            right = (knots[i + p + 1] - s) / b * lower[i + 1] if b > 0 and i + 1 < len(lower) \
                else 0.0
            N[i] = left + right
        return N

    def derivative(p: int, k: int) -> np.ndarray:
        """The k-th derivative of the degree-p functions."""
        if k == 0:
            return basis(p)
        lower = derivative(p - 1, k - 1)
        count = len(knots) - p - 1
        D = np.zeros(count)
        for i in range(count):
            a = knots[i + p] - knots[i]
            b = knots[i + p + 1] - knots[i + 1]
            D[i] = (p / a * lower[i] if a > 0 else 0.0) - \
                (p / b * lower[i + 1] if b > 0 and i + 1 < len(lower) else 0.0)
        return D

    return np.array([derivative(degree, k) for k in range(ders + 1)])


def quadrature(degree: int, m: int, points: int) -> Tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes s and weights (summing to 1) on [0, 1], `points`
    per nonempty knot span of the clamped uniform basis."""
    x, w = np.polynomial.legendre.leggauss(points)
    U = clamped_uniform_knots(degree, m)
    s, ws = [], []
    for a, b in zip(U[:-1], U[1:]):
        if b > a:
            s.extend((a + b) / 2 + (b - a) / 2 * x)
            ws.extend((b - a) / 2 * w)
    return np.array(s), np.array(ws)


# ---------------------------------------------------------------- the robot


def _rpy(rpy: Sequence[float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _floats(text: Optional[str], default: Sequence[float]) -> np.ndarray:
    return np.array([float(v) for v in text.split()]) if text else np.array(default, float)


@dataclass
class Body:
    """A rigid body on a link: mass, centre of mass c and the inertia about
    the centre Ic (3 x 3), all in the link's frame."""
    mass: float
    com: np.ndarray
    Ic: np.ndarray


@dataclass
class Joint:
    name: str
    parent: int                 # index of the parent joint, -1: the base
    R0: np.ndarray              # origin rotation (parent link frame -> joint frame at q = 0)
    p0: np.ndarray              # origin position
    axis: np.ndarray
    prismatic: bool
    lower: float
    upper: float
    velocity: float
    effort: float
    bodies: List[Body] = field(default_factory=list)


@dataclass
class Robot:
    """A fixed-base tree from a URDF: its moving joints in depth-first order
    of the file, each carrying the bodies of its link and of the links fixed
    to it; frames: URDF link name -> (joint index, R, p) of the link in the
    carrying joint's frame."""
    name: str
    joints: List[Joint]
    frames: Dict[str, Tuple[int, np.ndarray, np.ndarray]]
    gravity: np.ndarray

    @property
    def names(self) -> List[str]:
        return [j.name for j in self.joints]

    @classmethod
    def from_urdf(cls, text: str) -> "Robot":
        root = ET.fromstring(text)
        links = {l.get("name"): l for l in root.findall("link")}
        children: Dict[str, List[ET.Element]] = {}
        parents = set()
        for j in root.findall("joint"):
            children.setdefault(j.find("parent").get("link"), []).append(j)
            parents.add(j.find("child").get("link"))
        base = next(n for n in links if n not in parents)
        robot = cls(root.get("name", ""), [], {base: (-1, np.eye(3), np.zeros(3))},
                    np.array([0.0, 0.0, -9.81]))

        def inertial(link: ET.Element, R: np.ndarray, p: np.ndarray) -> Optional[Body]:
            el = link.find("inertial")
            if el is None:
                return None
            o = el.find("origin")
            xyz = _floats(o.get("xyz") if o is not None else None, [0, 0, 0])
            Ro = _rpy(_floats(o.get("rpy") if o is not None else None, [0, 0, 0]))
            i = el.find("inertia")
            g = {k: float(i.get(k, 0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            Ic = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                           [g["ixz"], g["iyz"], g["izz"]]])
            Rc = R @ Ro
            return Body(float(el.find("mass").get("value")), R @ xyz + p, Rc @ Ic @ Rc.T)

        def visit(link_name: str, carrier: int, R: np.ndarray, p: np.ndarray) -> None:
            for j in children.get(link_name, []):
                o = j.find("origin")
                xyz = _floats(o.get("xyz") if o is not None else None, [0, 0, 0])
                rpy = _floats(o.get("rpy") if o is not None else None, [0, 0, 0])
                Rj, pj = R @ _rpy(rpy), R @ xyz + p  # in the carrier's frame
                child = j.find("child").get("link")
                kind = j.get("type")
                if kind == "fixed":
                    robot.frames[child] = (carrier, Rj, pj)
                    b = inertial(links[child], Rj, pj)
                    if b is not None:
                        if carrier < 0:
                            pass  # fixed to the base: moves nothing
                        else:
                            robot.joints[carrier].bodies.append(b)
                    visit(child, carrier, Rj, pj)
                    continue
                if kind not in ("revolute", "continuous", "prismatic"):
                    raise ValueError(f"joint {j.get('name')}: type {kind} not supported")
                a = j.find("axis")
                axis = _floats(a.get("xyz") if a is not None else None, [1, 0, 0])
                lim = j.find("limit")
                get = (lambda k, d: float(lim.get(k, d))) if lim is not None else \
                    (lambda k, d: float(d))
                inf = math.inf
                lo, up = (get("lower", -inf), get("upper", inf)) if kind != "continuous" \
                    else (-inf, inf)
                robot.joints.append(Joint(j.get("name"), carrier, Rj, pj,
                                          axis / np.linalg.norm(axis), kind == "prismatic", lo,
                                          up, get("velocity", inf), get("effort", inf)))
                index = len(robot.joints) - 1
                robot.frames[child] = (index, np.eye(3), np.zeros(3))
                b = inertial(links[child], np.eye(3), np.zeros(3))
                if b is not None:
                    robot.joints[index].bodies.append(b)
                visit(child, index, np.eye(3), np.zeros(3))

        visit(base, -1, np.eye(3), np.zeros(3))
        return robot


def _skew(a: Any) -> Any:
    return ca.vertcat(ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]),
                      ca.horzcat(-a[1], a[0], 0))


def joint_transform(jt: Joint, q: Any) -> Tuple[Any, Any]:
    """(R, p) of a joint's frame in its parent's at joint value q (CasADi):
    the origin, then the rotation about the axis (Rodrigues) or the slide
    along it."""
    if jt.prismatic:
        return ca.DM(jt.R0), ca.DM(jt.p0) + ca.mtimes(ca.DM(jt.R0), ca.DM(jt.axis)) * q
    K = _skew(jt.axis)
    return (ca.mtimes(ca.DM(jt.R0), ca.DM.eye(3) + ca.sin(q) * K +
                      (1 - ca.cos(q)) * ca.mtimes(K, K)), ca.DM(jt.p0))


def rnea(robot: Robot, q: Any, qd: Any, qdd: Any, extra: Optional[Dict[int, Body]] = None,
         extra_mass: Any = 0.0) -> Any:
    """Joint torques (n, CasADi) by the recursive Newton-Euler algorithm in
    link frames (Craig's form). `extra`: {joint index: Body of 1 kg} scaled
    by `extra_mass` (a symbol): the payload."""
    n = len(robot.joints)
    w, dw, a = [None] * n, [None] * n, [None] * n
    R = [None] * n
    F, Nm = [None] * n, [None] * n
    g = ca.DM(robot.gravity)
    for i, jt in enumerate(robot.joints):
        ax = ca.DM(jt.axis)
        Ri, pi = joint_transform(jt, q[i])
        R[i] = Ri
        if jt.parent < 0:
            wp, dwp, ap = ca.DM.zeros(3), ca.DM.zeros(3), -g
        else:
            wp, dwp, ap = w[jt.parent], dw[jt.parent], a[jt.parent]
        Rt = Ri.T
        ap_here = ap + ca.cross(dwp, pi) + ca.cross(wp, ca.cross(wp, pi))
        if jt.prismatic:
            w[i] = ca.mtimes(Rt, wp)
            dw[i] = ca.mtimes(Rt, dwp)
            a[i] = ca.mtimes(Rt, ap_here) + 2 * ca.cross(w[i], ax * qd[i]) + ax * qdd[i]
        else:
            wi0 = ca.mtimes(Rt, wp)
            w[i] = wi0 + ax * qd[i]
            dw[i] = ca.mtimes(Rt, dwp) + ax * qdd[i] + ca.cross(wi0, ax * qd[i])
            a[i] = ca.mtimes(Rt, ap_here)
        bodies: List[Tuple[Any, Body]] = [(1.0, b) for b in jt.bodies]
        if extra and i in extra:
            bodies.append((extra_mass, extra[i]))
        Fi, Ni = ca.DM.zeros(3), ca.DM.zeros(3)
        for scale, b in bodies:  # the body's inertia times scale
            c, Ic = ca.DM(b.com), ca.DM(b.Ic)
            ac = a[i] + ca.cross(dw[i], c) + ca.cross(w[i], ca.cross(w[i], c))
            f = scale * b.mass * ac
            Fi = Fi + f
            Ni = Ni + scale * (ca.mtimes(Ic, dw[i]) + ca.cross(w[i], ca.mtimes(Ic, w[i]))) + \
                ca.cross(c, f)
        F[i], Nm[i] = Fi, Ni
    f_, n_ = [None] * n, [None] * n
    tau = [None] * n
    for i in reversed(range(n)):
        fi, ni = F[i], Nm[i]
        for k in range(i + 1, n):
            if robot.joints[k].parent == i:
                fk = ca.mtimes(R[k], f_[k])
                jk = robot.joints[k]
                pk = ca.DM(jk.p0)
                if jk.prismatic:
                    pk = pk + ca.mtimes(ca.DM(jk.R0), ca.DM(jk.axis)) * q[k]
                fi = fi + fk
                ni = ni + ca.mtimes(R[k], n_[k]) + ca.cross(pk, fk)
        f_[i], n_[i] = fi, ni
        ax = ca.DM(robot.joints[i].axis)
        tau[i] = ca.dot(ax, fi if robot.joints[i].prismatic else ni)
    return ca.vertcat(*tau)


def kinematics(robot: Robot, q: Any) -> List[Tuple[Any, Any]]:
    """(R, p) of every joint's frame in the base frame at q (CasADi), the
    transforms of rnea() composed from the base."""
    out: List[Tuple[Any, Any]] = []
    for i, jt in enumerate(robot.joints):
        Ri, pi = joint_transform(jt, q[i])
        if jt.parent < 0:
            out.append((Ri, pi))
        else:
            Rp, pp = out[jt.parent]
            out.append((ca.mtimes(Rp, Ri), pp + ca.mtimes(Rp, pi)))
    return out


def link_pose(robot: Robot, frames: List[Tuple[Any, Any]], link: str) -> Tuple[Any, Any]:
    """(R, p) of a URDF link in the base frame, from kinematics()' frames."""
    carrier, Rf, pf = robot.frames[link]
    if carrier < 0:
        return ca.DM(Rf), ca.DM(pf)
    R, p = frames[carrier]
    return ca.mtimes(R, ca.DM(Rf)), p + ca.mtimes(R, ca.DM(pf))


# ---------------------------------------------------------------- the 2R arm


@dataclass
class TwoLink:
    """A planar 2R arm in the x-z plane: joints about y, link i of length
    l_i along its x axis with mass m_i at c_i from its joint and inertia I_i
    about y at its centre; gravity g along -z. q = 0 holds the arm
    horizontal; q1 = pi/2 hangs it straight down."""
    l1: float = 0.6
    l2: float = 0.4
    m1: float = 2.0
    m2: float = 1.0
    c1: float = 0.3
    c2: float = 0.2
    I1: float = 0.06
    I2: float = 0.4 ** 2 / 12
    g: float = 9.81

    def urdf(self) -> str:
        link = lambda name, m, c, I: f"""  <link name="{name}">
    <inertial>
      <origin xyz="{c} 0 0"/>
      <mass value="{m}"/>
      <inertia ixx="{1e-4 * m}" ixy="0" ixz="0" iyy="{I}" iyz="0" izz="{I}"/>
    </inertial>
  </link>
"""  # noqa: E731
        joint = lambda name, parent, child, x: f"""  <joint name="{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{x} 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.3" upper="6.3" velocity="100" effort="1000"/>
  </joint>
"""  # noqa: E731
        return ('<?xml version="1.0"?>\n<robot name="two_link_casadi">\n  <link name="base"/>\n'
                + link("upper", self.m1, self.c1, self.I1) + link("fore", self.m2, self.c2, self.I2)
                + joint("shoulder", "base", "upper", 0.0) + joint("elbow", "upper", "fore", self.l1)
                + "</robot>\n")

    def mass_matrix(self, q: Any) -> Any:
        c = ca.cos(q[1])
        h = self.m2 * self.l1 * self.c2
        m22 = self.I2 + self.m2 * self.c2 ** 2
        m11 = self.I1 + self.m1 * self.c1 ** 2 + self.m2 * self.l1 ** 2 + m22 + 2 * h * c
        m12 = m22 + h * c
        return ca.vertcat(ca.horzcat(m11, m12), ca.horzcat(m12, m22))

    def bias(self, q: Any, qd: Any) -> Any:
        """Coriolis, centrifugal and gravity torques."""
        h = self.m2 * self.l1 * self.c2 * ca.sin(q[1])
        a, b = ca.cos(q[0]), ca.cos(q[0] + q[1])
        g1 = -self.g * ((self.m1 * self.c1 + self.m2 * self.l1) * a + self.m2 * self.c2 * b)
        g2 = -self.g * self.m2 * self.c2 * b
        return ca.vertcat(-h * (2 * qd[0] * qd[1] + qd[1] ** 2) + g1, h * qd[0] ** 2 + g2)

    def torque(self, q: Any, qd: Any, qdd: Any, mass: Any = 0.0) -> Any:
        return ca.mtimes(self.mass_matrix(q), qdd) + self.bias(q, qd)

    def acceleration(self, q: Any, qd: Any, tau: Any) -> Any:
        M = self.mass_matrix(q)
        r = tau - self.bias(q, qd)
        det = M[0, 0] * M[1, 1] - M[0, 1] ** 2
        return ca.vertcat(M[1, 1] * r[0] - M[0, 1] * r[1], M[0, 0] * r[1] - M[0, 1] * r[0]) / det


def collocation(arm: TwoLink, q0: Sequence[float], q1: Sequence[float], T: float, N: int,
                tol: float = 1e-11, seed: Optional[int] = None,
                start: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """min integral 1/2 |tau|^2 dt by Hermite-Simpson collocation (separated
    form) on N equal intervals: states (q, qd) at the nodes and midpoints,
    controls tau at both, forward dynamics, Simpson's rule for the cost.
    The initial guess: a quintic smoothstep from q0 to q1 (plus, with a
    seed, a random rest-to-rest wiggle of up to 1 rad) and its torques; or
    `start`, a coarser solution, interpolated (grid refinement that stays in
    its basin: the problem is not convex)."""
    wiggle = np.random.default_rng(seed).uniform(-1, 1, (3, 2)) if seed is not None \
        else np.zeros((3, 2))
    h = T / N
    X = ca.SX.sym("X", 4, N + 1)
    Xm = ca.SX.sym("Xm", 4, N)
    U = ca.SX.sym("U", 2, N + 1)
    Um = ca.SX.sym("Um", 2, N)
    x_, u_ = ca.SX.sym("x", 4), ca.SX.sym("u", 2)
    f = ca.Function("f", [x_, u_], [ca.vertcat(x_[2:], arm.acceleration(x_[:2], x_[2:], u_))])
    F, Fm = f.map(N + 1)(X, U), f.map(N)(Xm, Um)
    g = [Xm - (X[:, :-1] + X[:, 1:]) / 2 - h / 8 * (F[:, :-1] - F[:, 1:]),
         X[:, 1:] - X[:, :-1] - h / 6 * (F[:, :-1] + 4 * Fm + F[:, 1:])]
    L = lambda u: 0.5 * ca.sum1(u ** 2)  # noqa: E731
    Lk = L(U)
    J = h / 6 * (ca.sum2(Lk[:-1] + Lk[1:]) + 4 * ca.sum2(L(Um)))
    w = ca.vertcat(ca.vec(X), ca.vec(Xm), ca.vec(U), ca.vec(Um))
    lbw, ubw = np.full(w.shape[0], -np.inf), np.full(w.shape[0], np.inf)
    for k, val in ((0, list(q0) + [0, 0]), (N, list(q1) + [0, 0])):
        lbw[4 * k:4 * k + 4] = ubw[4 * k:4 * k + 4] = val
    # initial guess: a smoothstep from q0 to q1 and its inverse dynamics
    def guess(t: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        s = t / T
        dq = np.subtract(q1, q0)
        q = np.outer(10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5, dq) + q0
        qd = np.outer((30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / T, dq)
        qdd = np.outer((60 * s - 180 * s ** 2 + 120 * s ** 3) / T ** 2, dq)
        for k, a in enumerate(wiggle, 1):  # a sin^2(k pi s): at rest at both ends
            q = q + np.outer(np.sin(k * np.pi * s) ** 2, a)
            qd = qd + np.outer(k * np.pi * np.sin(2 * k * np.pi * s) / T, a)
            qdd = qdd + np.outer(2 * (k * np.pi) ** 2 * np.cos(2 * k * np.pi * s) / T ** 2, a)
        tau = np.array([np.array(arm.torque(ca.DM(a), ca.DM(b), ca.DM(c))).ravel()
                        for a, b, c in zip(q, qd, qdd)])
        return np.hstack([q, qd]).T, tau.T
    if start is not None:
        def guess(t: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:  # noqa: F811
            at = lambda y: np.array([np.interp(t, start["t"], c) for c in y.T])  # noqa: E731
            return np.vstack([at(start["q"]), at(start["qd"])]), at(start["tau"])
    tk, tm = np.linspace(0, T, N + 1), (np.arange(N) + 0.5) * h
    (Xg, Ug), (Xmg, Umg) = guess(tk), guess(tm)
    w0 = np.concatenate([Xg.ravel("F"), Xmg.ravel("F"), Ug.ravel("F"), Umg.ravel("F")])
    solver = ca.nlpsol("colloc", "ipopt", {"x": w, "f": J, "g": ca.vertcat(ca.vec(g[0]),
                                                                              ca.vec(g[1]))},
                       {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes",
                                                        "tol": tol}})
    t0 = time.perf_counter()
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=0, ubg=0)
    st = solver.stats()
    wopt = np.array(sol["x"]).ravel()
    Xs = wopt[:4 * (N + 1)].reshape(N + 1, 4)
    Us = wopt[4 * (2 * N + 1):4 * (2 * N + 1) + 2 * (N + 1)].reshape(N + 1, 2)
    return {"J": float(sol["f"]), "N": N, "status": st["return_status"], "t": tk,
            "q": Xs[:, :2], "qd": Xs[:, 2:], "tau": Us,
            "success": st["success"], "iterations": st["iter_count"],
            "time": time.perf_counter() - t0}


# ---------------------------------------------------------------- the spline NLP


def _per_joint(names: Sequence[str], value: Any, default: float) -> np.ndarray:
    out = np.full(len(names), float(default))
    if isinstance(value, Mapping):
        for k, v in value.items():
            out[list(names).index(k)] = float(v)
    elif isinstance(value, (list, tuple)):
        if len(value) != len(names):
            raise ValueError(f"{len(value)} values for {len(names)} joints")
        out[:] = [float(v) for v in value]
    else:
        out[:] = float(value)
    return out


def _limits(names: Sequence[str], value: Any, urdf: Sequence[float]) -> np.ndarray:
    """[limits] velocity or torque per joint: true (the URDF's), false, or
    per joint; 0 for none."""
    if isinstance(value, bool):
        out = np.array(urdf, float) if value else np.zeros(len(names))
    else:
        out = _per_joint(names, value, np.inf)
    out[~np.isfinite(out)] = 0.0
    return out


def _box_unit(size: Sequence[float]) -> np.ndarray:
    a, b, c = (float(v) for v in size)
    return np.diag([(b * b + c * c) / 12, (a * a + c * c) / 12, (a * a + b * b) / 12])


SUPPORTED = {"model": {"urdf", "gravity"},
             "trajectory": {"degree", "control_points", "duration", "duration_bounds", "locked"},
             "start": {"q"}, "goal": {"q"},
             "cost": {"effort", "weights", "payload", "velocity", "acceleration", "jerk",
                      "duration"},
             "limits": {"position", "velocity", "acceleration", "jerk", "torque",
                        "velocity_scale", "acceleration_scale", "torque_scale", "method",
                        "check_points", "refine"},
             # waypoints (position at an instant) and path constraints (bounds on a
             # point's coordinates, a link axis' tilt from up, over an interval)
             "cartesian": {"link", "point", "position", "axes", "at", "at_fraction", "during",
                           "during_fraction", "lower", "upper", "tilt", "axis", "up"},
             "payload": {"link", "mass", "bounds", "shape", "size", "offset"},
             "drives": {"armature", "viscous", "coulomb", "coulomb_speed"},
             # hessian is poe's choice of solver, not part of the problem (CasADi's:
             # make_solver's argument)
             "solver": {"tol", "max_iter", "max_time", "print_level", "gradient",
                        "quadrature_points", "lbfgs_history", "hessian"}}


def _derivative_point(U: np.ndarray, p: int, i: int, order: int, P: Any) -> Any:
    """Control point i of the order-th derivative in s of the B-spline with
    control points P (rows) and knots U (Piegl & Tiller eq. 3.8, applied
    order times): Q_i^(k) = (p - k + 1) (Q_(i+1)^(k-1) - Q_i^(k-1)) /
    (u_(i+p+1) - u_(i+k)), Q^(0) = P."""
    level = [P[i + a, :] for a in range(order + 1)]
    for k in range(1, order + 1):
        level = [(p - k + 1) * (level[a + 1] - level[a]) / (U[i + a + p + 1] - U[i + a + k])
                 for a in range(order + 1 - k)]
    return level[0]


AXIS = {"x": 0, "y": 1, "z": 2}
TILT = 6  # a Cartesian row's component: 0-2 the axes, 6 the tilt (Result.added_rows)


def _components(item: Mapping[str, Any]) -> List[int]:
    """The components a path constraint bounds (AXIS, TILT)."""
    bounded = set(item.get("lower", {})) | set(item.get("upper", {}))
    return [AXIS[a] for a in "xyz" if a in bounded] + ([TILT] if "tilt" in item else [])


class SplineNLP:
    """The B-spline problem of a poe problem file (docs/problems.md) as a
    CasADi NLP, written from the file's meaning, not from poe's code paths:
    the same variables in the same order (interior control points row-major,
    then T if free, then the payload mass), the same cost effort J -
    payload_weight m (+ the [cost] velocity, acceleration, jerk and duration
    terms) with J by Gauss-Legendre on each knot span, the same bounds (joint
    limits on control points, locked joints fixed) and the same constraint
    rows: velocity, acceleration and jerk limits by the convex hull of the
    derivative's B-spline control points (method "hull", the default: the
    r-th differences Q_i^(r), Piegl & Tiller eq. 3.8, within L T^r; two rows
    Q/L -+ T^r with a free T) or at the interior check times (method
    "sampled"); the drive torque at the check times t_k = k T / (K - 1) and
    at the (joint, s) of `torque_rows`; the [[cartesian]] waypoints
    (position equalities at their instant) and path constraints (bounds on a
    point's coordinates, up . R axis >= cos(tilt)) at the check times inside
    their interval and at the (component, s) of `cartesian_rows`. The
    torque_rows and cartesian_rows are the rows poe's dense-grid refinement
    added (Result.added_rows), so that this is the NLP poe ended with (the
    refine key itself is poe's process, not part of the NLP). Supports the
    keys of SUPPORTED (not: orientation waypoints, free ends, passive
    joints, terminal cost, initial guesses).

    torque(q, qd, qdd, payload_mass) -> rigid-body tau; default: rnea() on
    the URDF."""

    def __init__(self, spec: Mapping[str, Any], base: Path = Path("."),
                 torque: Any = None,
                 torque_rows: Sequence[Tuple[int, float]] = (),
                 cartesian_rows: Sequence[Tuple[int, float]] = ()) -> None:
        for table, value in spec.items():
            if table not in SUPPORTED:
                raise NotImplementedError(f"[{table}]: not in the CasADi formulation")
            keys = set().union(*value) if isinstance(value, list) else set(value)
            extra = keys - SUPPORTED[table]
            if extra:
                raise NotImplementedError(f"[{table}] {', '.join(sorted(extra))}: not in the "
                                          "CasADi formulation")
        g = lambda t, k, d: spec.get(t, {}).get(k, d)  # noqa: E731
        self.robot = Robot.from_urdf((Path(base) / spec["model"]["urdf"]).read_text())
        if "gravity" in spec["model"]:
            self.robot.gravity = np.array(spec["model"]["gravity"], float)
        names = self.robot.names
        self.n = n = len(names)
        self.p = p = int(g("trajectory", "degree", 3))
        self.m = m = int(g("trajectory", "control_points", 8))
        self.r = r = (p + 1) // 2
        self.q0 = _per_joint(names, g("start", "q", 0.0), 0.0)
        self.q1 = _per_joint(names, g("goal", "q", 0.0), 0.0)
        self.T0 = float(g("trajectory", "duration", 1.0))
        self.Tb = g("trajectory", "duration_bounds", None)
        self.free_T = self.Tb is not None and self.Tb[0] < self.Tb[1]
        locked = [names.index(k) for k in g("trajectory", "locked", [])]
        self.effort_weight = float(g("cost", "effort", 1.0))
        self.w = _per_joint(names, g("cost", "weights", 1.0), 1.0)
        self.payload_weight = float(g("cost", "payload", 0.0))
        self.points = int(g("solver", "quadrature_points", 8))
        K = int(g("limits", "check_points", 50))
        extra: Dict[int, Body] = {}
        pay = spec.get("payload")
        if pay:
            carrier, Rf, pf = self.robot.frames[pay["link"]]
            shape = pay.get("shape", "point")
            Ic = np.zeros((3, 3)) if shape == "point" else _box_unit(pay["size"])
            com = pf + Rf @ np.array(pay.get("offset", [0, 0, 0]), float)
            extra[carrier] = Body(1.0, com, Rf @ Ic @ Rf.T)
            self.mass0 = float(pay.get("mass", 0.0))
            self.mass_bounds = [float(v) for v in pay.get("bounds", [self.mass0] * 2)]
        dr = spec.get("drives")
        if dr is not None:
            arm = _per_joint(names, dr.get("armature", 0.0), 0.0)
            vis = _per_joint(names, dr.get("viscous", 0.0), 0.0)
            cou = _per_joint(names, dr.get("coulomb", 0.0), 0.0)
            eps = float(dr.get("coulomb_speed", 0.05))
        base_torque = torque or (lambda q, qd, qdd, mass: rnea(self.robot, q, qd, qdd, extra,
                                                               mass))

        def drive_torque(q: Any, qd: Any, qdd: Any, mass: Any) -> Any:
            tau = base_torque(q, qd, qdd, mass)
            if dr is not None:
                tau = tau + arm * qdd + vis * qd + cou * ca.tanh(qd / eps)
            return tau

        # variables
        nint = m - 2 * r
        self.nx = nx = nint * n + self.free_T + bool(pay)
        x = ca.SX.sym("x", nx)
        rows = [ca.DM(self.q0).T] * r + [x[i * n:(i + 1) * n].T for i in range(nint)] + \
            [ca.DM(self.q1).T] * r
        P = ca.vertcat(*rows)
        T = x[nint * n] if self.free_T else self.T0
        mass = x[nx - 1] if pay else 0.0
        # bounds
        lo = np.array([j.lower for j in self.robot.joints])
        hi = np.array([j.upper for j in self.robot.joints])
        if not bool(g("limits", "position", True)):
            lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
        lo, hi = lo.copy(), hi.copy()
        lo[locked] = hi[locked] = self.q0[locked]
        self.lbx = np.concatenate([np.tile(lo, nint)] + ([[self.Tb[0]]] if self.free_T else [])
                                  + ([[self.mass_bounds[0]]] if pay else []))
        self.ubx = np.concatenate([np.tile(hi, nint)] + ([[self.Tb[1]]] if self.free_T else [])
                                  + ([[self.mass_bounds[1]]] if pay else []))
        # the initial guess: the straight line, evenly spaced interior points
        f = np.arange(1, nint + 1) / (nint + 1)
        x0 = [(self.q0 + fi * (self.q1 - self.q0)) for fi in f]
        self.x0 = np.concatenate(x0 + ([[self.T0]] if self.free_T else []) +
                                 ([[self.mass0]] if pay else []))
        # cost
        U = clamped_uniform_knots(p, m)
        s, ws = quadrature(p, m, self.points)
        qsym, qdsym, qddsym = (ca.SX.sym(k, n) for k in ("q", "qd", "qdd"))
        msym = ca.SX.sym("m")
        tau_f = ca.Function("tau", [qsym, qdsym, qddsym, msym],
                            [drive_torque(qsym, qdsym, qddsym, msym)])
        self.tau_function = tau_f

        def states(svals: np.ndarray, ders: int = 2) -> List[Any]:
            """q and its first `ders` derivatives in t at s = svals, each n x N."""
            B = np.array([bspline_basis(U, p, si, ders) for si in svals])  # (N, ders + 1, m)
            return [ca.mtimes(ca.DM(B[:, k]), P).T / T ** k for k in range(ders + 1)]

        qn, qdn, qddn = states(s)
        tau_nodes = tau_f.map(len(s))(qn, qdn, qddn, mass)  # n x N
        J = T * ca.sum2(ca.DM(ws).T * 0.5 * ca.sum1((ca.DM(self.w) * tau_nodes) ** 2))
        self.J = ca.Function("J", [x], [J])
        cost = self.effort_weight * J - self.payload_weight * mass
        # the costs on the derivatives, sum_j w_j integral 1/2 (d^r q_j / dt^r)^2 dt, by the
        # same rule (exact: the integrands are polynomials of degree 2 (p - r) on each span)
        for order, key in enumerate(("velocity", "acceleration", "jerk"), 1):
            wr = _per_joint(names, g("cost", key, 0.0), 0.0)
            if wr.any():
                d = states(s, order)[order]
                cost = cost + T * ca.sum2(ca.DM(ws).T * 0.5 * ca.sum1(ca.DM(wr) * d ** 2))
        cost = cost + float(g("cost", "duration", 0.0)) * T
        # constraints: derivative limits (the hull's rows, or per interior check time), torque
        gs, lbg, ubg = [], [], []

        def rows(values: Sequence[Any], lo: Sequence[float], hi: Sequence[float]) -> None:
            gs.extend(values)
            lbg.extend(lo)
            ubg.extend(hi)

        urdf_limits = {"velocity": [j.velocity for j in self.robot.joints],
                       "torque": [j.effort for j in self.robot.joints]}
        scales = {"velocity": "velocity_scale", "acceleration": "acceleration_scale",
                  "torque": "torque_scale"}

        def limit(key: str) -> np.ndarray:
            return _limits(names, g("limits", key, False), urdf_limits.get(key, [0.0] * n)) * \
                float(g("limits", scales.get(key, ""), 1.0))

        hull = g("limits", "method", "hull") == "hull"
        sk = np.arange(K) / (K - 1)
        fixed = [0 <= i < r or m - r <= i < m for i in range(m)]  # the rest ends' repeats
        for order, key in enumerate(("velocity", "acceleration", "jerk"), 1):
            L = limit(key)
            if not L.any():
                continue
            if not hull:
                d = states(sk, order)[order]
                for k in range(1, K - 1):
                    rows([d[j, k] for j in range(n) if L[j] > 0],
                         [-L[j] for j in range(n) if L[j] > 0],
                         [L[j] for j in range(n) if L[j] > 0])
                continue
            for i in range(m - order):  # the rows with a free control point
                if all(fixed[i:i + order + 1]):
                    continue
                Q = _derivative_point(U, p, i, order, P)
                for j in range(n):
                    if L[j] > 0 and j not in locked:
                        if self.free_T:
                            rows([Q[j] / L[j] - T ** order, Q[j] / L[j] + T ** order],
                                 [-np.inf, 0.0], [0.0, np.inf])
                        else:
                            rows([Q[j] / (L[j] * T ** order)], [-1.0], [1.0])
        tmax = limit("torque")
        if tmax.any():
            times = list(sk) + [si for _, si in torque_rows]
            joints = [[j for j in range(n) if tmax[j] > 0]] * K + [[j] for j, _ in torque_rows]
            qk, qdk, qddk = states(np.array(times))
            tau_k = tau_f.map(len(times))(qk, qdk, qddk, mass)
            for k, js in enumerate(joints):
                rows([tau_k[j, k] for j in js], [-tmax[j] for j in js], [tmax[j] for j in js])
        self._cartesian(spec, K, states, cartesian_rows, rows)
        self.x, self.cost = x, cost
        self.g = ca.vertcat(*gs) if gs else ca.SX(0, 1)
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        self.solver_spec = spec.get("solver", {})

    def _cartesian(self, spec: Mapping[str, Any], K: int, states: Any,
                   added: Sequence[Tuple[int, float]], rows: Any) -> None:
        """The [[cartesian]] rows: a waypoint's equalities on the point's
        coordinates (its axes) at its instant; a path constraint's bounds on
        them and up . R axis >= cos(tilt) at its interval's ends and the
        check times k / (K - 1) inside it (none at a fixed end: both ends
        are), and at the (component, s) of `added` (poe's refinement)."""
        entries = spec.get("cartesian", [])
        path = [e for e, item in enumerate(entries) if "position" not in item]
        qs = ca.SX.sym("q", self.n)
        frames = kinematics(self.robot, qs)
        T0 = self.T0

        def fraction(item: Mapping[str, Any], key: str, default: Any) -> Any:
            if f"{key}_fraction" in item:
                return item[f"{key}_fraction"]
            v = item.get(key, default)
            if v in ("start", "end"):
                return 0.0 if v == "start" else 1.0
            if v == "all":
                return (0.0, 1.0)
            return v / T0 if isinstance(v, (int, float)) else tuple(a / T0 for a in v)

        for e, item in enumerate(entries):
            R, pos = link_pose(self.robot, frames, item["link"])
            x = pos + ca.mtimes(R, ca.DM(item.get("point", [0.0, 0.0, 0.0])))
            if "position" in item:  # a waypoint
                s = fraction(item, "at", "start")
                axes = [AXIS[a] for a in "xyz" if a in item.get("axes", "xyz")]
                if 0 < s < 1:
                    f = ca.Function("waypoint", [qs], [ca.vertcat(*[x[a] for a in axes])])
                    v = f(states(np.array([s]), 0)[0])
                    rows([v[k] for k in range(len(axes))],
                         [item["position"][a] for a in axes], [item["position"][a] for a in axes])
                continue
            lo, hi = item.get("lower", {}), item.get("upper", {})
            comps = [AXIS[a] for a in "xyz" if a in lo or a in hi]
            values = [x[c] for c in comps]
            bounds = [(lo.get(a, -np.inf), hi.get(a, np.inf)) for a in "xyz" if a in lo or a in hi]
            if "tilt" in item:
                axis = np.array(item.get("axis", [0.0, 0.0, 1.0]), float)
                up = np.array(item.get("up", [0.0, 0.0, 1.0]), float)
                values.append(ca.dot(ca.DM(up / np.linalg.norm(up)),
                                     ca.mtimes(R, ca.DM(axis / np.linalg.norm(axis)))))
                comps.append(TILT)
                bounds.append((math.cos(item["tilt"]), np.inf))
            f = ca.Function("path", [qs], [ca.vertcat(*values)])
            s0, s1 = fraction(item, "during", "all")
            times = [(s, list(range(len(comps)))) for s in
                     [s0] + [k / (K - 1) for k in range(K) if s0 < k / (K - 1) < s1] + [s1]
                     if 0 < s < 1]
            for c, s in added:
                owners = [o for o in path if c in _components(entries[o])]
                if len(owners) != 1:
                    raise NotImplementedError(f"an added Cartesian row on component {c}: "
                                              f"{len(owners)} path entries bound it")
                if owners[0] == e:
                    times.append((s, [comps.index(c)]))
            if not times:
                continue
            v = f.map(len(times))(states(np.array([s for s, _ in times]), 0)[0])
            for k, (_, which) in enumerate(times):
                rows([v[c, k] for c in which], [bounds[c][0] for c in which],
                     [bounds[c][1] for c in which])

    def options(self, hessian: str = "limited-memory") -> Dict[str, Any]:
        """Ipopt options as poe_opt_solve sets them (libpoe/opt/solve.c), or
        with CasADi's exact Hessian (hessian="exact")."""
        sv = self.solver_spec
        o: Dict[str, Any] = {"sb": "yes", "tol": float(sv.get("tol", 1e-8)),
                             "max_iter": int(sv.get("max_iter", 3000)),
                             "max_cpu_time": float(sv.get("max_time", 600)),
                             "print_level": int(sv.get("print_level", 0))}
        if hessian == "limited-memory":  # poe's memory: as given, or 2 nx within [50, 200]
            history = int(sv.get("lbfgs_history", 0)) or min(200, max(50, 2 * self.nx))
            o.update({"hessian_approximation": "limited-memory",
                      "limited_memory_max_history": history,
                      "limited_memory_aug_solver": "extended"})
        return o

    def make_solver(self, hessian: str = "limited-memory", **ipopt: Any) -> Any:
        o = self.options(hessian)
        o.update(ipopt)
        return ca.nlpsol("spline", "ipopt", {"x": self.x, "f": self.cost, "g": self.g},
                         {"print_time": False, "ipopt": o})

    def solve(self, solver: Any = None, x0: Optional[np.ndarray] = None) -> Dict[str, Any]:
        solver = solver or self.make_solver()
        t0 = time.perf_counter()
        sol = solver(x0=self.x0 if x0 is None else x0, lbx=self.lbx, ubx=self.ubx,
                     lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        st = solver.stats()
        xs = np.array(sol["x"]).ravel()
        return {"x": xs, "cost": float(sol["f"]), "effort": float(self.J(xs)),
                "P": self.control_points(xs), "status": st["return_status"],
                "success": bool(st["success"]), "iterations": int(st["iter_count"]),
                "time": wall}

    def control_points(self, x: np.ndarray) -> np.ndarray:
        nint = self.m - 2 * self.r
        return np.vstack([self.q0] * self.r + [x[:nint * self.n].reshape(nint, self.n)]
                         + [self.q1] * self.r)


# ---------------------------------------------------------------- the comparison

Q0 = (1.0, 0.5)           # [rad]: the upper arm 57 degrees below the horizontal
Q1 = (0.2, 1.2)           # raised to 11 degrees below it, the elbow bent further
DURATION = 0.5            # [s]
REL_EQUAL = 1e-6          # poe's optimum vs CasADi's on the same spline space
MS = (5, 6, 7, 9, 11, 15, 19, 27, 35)  # control points (nested: 5 7 11 19 35, 6 9 15 27)
GRIDS = (50, 100, 200, 400)     # collocation intervals
LARGE: Tuple[int, ...] = ()  # more sizes to report, not to claim anything about
QUICK = {"ms": (5, 7, 11), "grids": (40, 80), "starts": 0, "large": ()}


def _spec(urdf: str, m: int, q0: Sequence[float], q1: Sequence[float],
          T: float) -> Dict[str, Any]:
    return {"model": {"urdf": urdf}, "trajectory": {"degree": 3, "control_points": m,
                                                     "duration": T},
            "start": {"q": list(q0)}, "goal": {"q": list(q1)}, "limits": {"position": False}}


def known_optimum(ms: Sequence[int] = MS, grids: Sequence[int] = GRIDS, starts: int = 20,
                  large: Sequence[int] = LARGE, arm: Optional[TwoLink] = None,
                  q0: Sequence[float] = Q0, q1: Sequence[float] = Q1,
                  T: float = DURATION) -> Dict[str, Any]:
    """Solves the 2R problem three ways; returns the numbers of the tables.
    starts: collocation multistarts (random initial guesses, the coarsest
    grid) that check that the optimum of the smoothstep guess is the lowest
    found; large: spline sizes to report beyond the claims."""
    import poe
    arm = arm or TwoLink()
    out: Dict[str, Any] = {"rows": [], "large": [], "colloc": []}
    for N in grids:  # each grid from the coarser one's solution
        out["colloc"].append(collocation(arm, q0, q1, T, N,
                                         start=out["colloc"][-1] if out["colloc"] else None))
    fine = out["colloc"][-1]
    found = [collocation(arm, q0, q1, T, grids[0], seed=k)["J"] for k in range(starts)]
    out["starts"] = found
    closed_torque = lambda q, qd, qdd, mass: arm.torque(q, qd, qdd)  # noqa: E731
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "two_link.urdf"
        path.write_text(arm.urdf())
        # the closed form against the URDF read two ways: this file's RNEA, poe's
        robot = Robot.from_urdf(arm.urdf())
        model = poe.Model.from_urdf(path)
        rng = np.random.default_rng(7)
        qs, qds, qdds = (ca.SX.sym(k, 2) for k in ("q", "qd", "qdd"))
        closed = ca.Function("closed", [qs, qds, qdds], [arm.torque(qs, qds, qdds)])
        ours = ca.Function("rnea", [qs, qds, qdds], [rnea(robot, qs, qds, qdds)])
        e_rnea = e_poe = 0.0
        for _ in range(50):
            st = rng.uniform(-3, 3, (3, 2))
            t = np.array(closed(*st)).ravel()
            e_rnea = max(e_rnea, float(np.max(np.abs(np.array(ours(*st)).ravel() - t))))
            e_poe = max(e_poe, float(np.max(np.abs(model.inverse_dynamics(*st) - t))))
        out["check_rnea"], out["check_poe"] = e_rnea, e_poe
        for m in list(ms) + list(large):
            spec = _spec(path.name, m, q0, q1, T)
            t0 = time.perf_counter()
            r = poe.Problem.from_dict(spec, tmp).solve()
            t_poe = time.perf_counter() - t0
            nlp = SplineNLP(spec, Path(tmp), torque=closed_torque)
            c = nlp.solve(nlp.make_solver("exact", tol=1e-12))
            lb = nlp.solve(nlp.make_solver("limited-memory"))
            # poe's control points, J by a 24-point rule per span (quadrature error)
            fine_q = SplineNLP(dict(spec, solver={"quadrature_points": 24}), Path(tmp),
                               torque=closed_torque)
            xp = r.control_points[2:m - 2].ravel()
            q_poe = r.spline().sample(fine["t"])[0]
            out["large" if m in large else "rows"].append({
                "m": m, "poe": r.effort, "poe_ok": r.success, "poe_status": r.status,
                "poe_iter": r.iterations, "poe_time": t_poe,
                "spline": c["effort"], "spline_ok": c["success"],
                "spline_iter": c["iterations"], "dP": float(np.max(np.abs(r.control_points -
                                                                            c["P"]))),
                "lbfgs": lb["effort"], "lbfgs_status": lb["status"],
                "lbfgs_iter": lb["iterations"], "poe_fine": float(fine_q.J(xp)),
                "dq": float(np.max(np.abs(q_poe - fine["q"])))})
        # the spline problem through this file's URDF RNEA, at the largest m: the
        # formulation bench/solve.py times
        nlp = SplineNLP(_spec(path.name, ms[-1], q0, q1, T), Path(tmp))
        out["spline_rnea"] = nlp.solve(nlp.make_solver("exact", tol=1e-12))["effort"]
    Js = [c["J"] for c in out["colloc"]]
    out["J_star"] = Js[-1] + (Js[-1] - Js[-2]) / 15  # Richardson, O(h^4)
    out["J_star_err"] = abs(Js[-1] - Js[-2]) / 15
    if len(Js) >= 3 and Js[-1] != Js[-2]:
        out["order"] = math.log2(abs((Js[-3] - Js[-2]) / (Js[-2] - Js[-1])))
    return out


def check(out: Dict[str, Any]) -> List[str]:
    """The claims; returns the ones that fail (empty: all hold)."""
    bad = []
    Js = out["J_star"]
    slack = max(10 * out["J_star_err"], 1e-9 * Js)
    for c in out["colloc"]:
        if not c["success"]:
            bad.append(f"collocation N = {c['N']}: {c['status']}")
    if any(J < out["colloc"][0]["J"] - 1e-6 * Js for J in out["starts"]):
        bad.append(f"a collocation multistart found a lower optimum ({min(out['starts']):.8g})")
    prev = math.inf
    for row in out["rows"]:
        m = row["m"]
        if not (row["poe_ok"] and row["spline_ok"]):
            bad.append(f"m = {m}: a solver did not converge (poe: {row['poe_status']})")
        rel = row["poe"] / row["spline"] - 1
        if abs(rel) > REL_EQUAL:
            bad.append(f"m = {m}: poe {row['poe']:.10g} vs CasADi {row['spline']:.10g} "
                       f"({rel:+.1e} relative)")
        if row["poe"] < Js - slack:
            bad.append(f"m = {m}: poe's {row['poe']:.10g} is below the collocation optimum "
                       f"{Js:.10g}")
        if not row["poe"] < prev:
            bad.append(f"m = {m}: poe's optimum {row['poe']:.10g} does not decrease with m")
        prev = row["poe"]
    return bad


def table(out: Dict[str, Any]) -> str:
    Js = out["J_star"]
    head = ["| m | poe J | CasADi spline J | poe / CasADi - 1 | max abs dP [rad] | "
            "poe / J* - 1 | max abs dq [rad] | iter: poe | CasADi exact | CasADi L-BFGS |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]

    def line(r: Dict[str, Any]) -> str:
        mark = lambda ok, s: "" if ok in ("Solve_Succeeded", True) else f" ({s})"  # noqa: E731
        return (f"| {r['m']} | {r['poe']:.10f} | {r['spline']:.10f} | "
                f"{r['poe'] / r['spline'] - 1:+.1e} | {r['dP']:.1e} | {r['poe'] / Js - 1:.2e} | "
                f"{r['dq']:.1e} | {r['poe_iter']}{mark(r['poe_status'], r['poe_status'])} | "
                f"{r['spline_iter']} | {r['lbfgs_iter']}"
                f"{mark(r['lbfgs_status'], r['lbfgs_status'])} |")

    lines = head + [line(r) for r in out["rows"]]
    if out["large"]:
        lines += ["", "Beyond the claims:", ""]
        lines += head + [line(r) for r in out["large"]]
    lines += ["", "| collocation N | J_N | J_N - J_(previous N) | Ipopt iter |",
              "|---:|---:|---:|---:|"]
    prev = None
    for c in out["colloc"]:
        d = "" if prev is None else f"{c['J'] - prev:+.2e}"
        lines.append(f"| {c['N']} | {c['J']:.10f} | {d} | {c['iterations']} |")
        prev = c["J"]
    order = f", observed order {out['order']:.2f}" if "order" in out else ""
    lines += ["", f"J* (Richardson extrapolation of the two finest grids) = {Js:.10f} "
              f"(+- {out['J_star_err']:.1e}{order})."]
    if out["starts"]:
        lo = min(out["starts"])
        same = sum(abs(J - out["colloc"][0]["J"]) < 1e-6 * Js for J in out["starts"])
        lines.append(f"Multistart: {len(out['starts'])} random initial guesses on N = "
                     f"{out['colloc'][0]['N']}: {same} reach the same optimum, the lowest found "
                     f"is {lo:.6f} (local optima above it: the problem is not convex).")
    rows = out["rows"] + out["large"]
    q = max(abs(r["poe_fine"] / r["poe"] - 1) for r in rows)
    lines.append(f"Quadrature: poe's J (8 Gauss points per span) vs the same spline with 24: "
                 f"at most {q:.1e} relative.")
    lines.append(f"Dynamics: closed form vs this file's URDF RNEA {out['check_rnea']:.1e} N m, "
                 f"vs poe's RNEA {out['check_poe']:.1e} N m (50 random states); the spline "
                 f"problem at m = {out['rows'][-1]['m']} with the URDF RNEA: "
                 f"{out['spline_rnea'] / out['rows'][-1]['spline'] - 1:+.1e} relative.")
    lines.append("dP: poe's control points - CasADi's (exact Hessian); dq: poe's q(t) - the "
                 "finest collocation solution's, at its nodes.")
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="the test's size (a few seconds)")
    args = ap.parse_args(argv)
    if ca is None:
        print("compare_casadi: casadi is not installed (pip install casadi)", file=sys.stderr)
        return 2
    arm = TwoLink()
    print(f"2R arm: l = ({arm.l1}, {arm.l2}) m, m = ({arm.m1}, {arm.m2}) kg, gravity "
          f"{arm.g} m/s^2; rest to rest from q = {Q0} to {Q1} rad in T = {DURATION} s; "
          f"J = integral 1/2 |tau|^2 dt [N^2 m^2 s]; J* the collocation optimum\n")
    t0 = time.perf_counter()
    out = known_optimum(**QUICK) if args.quick else known_optimum()
    print(table(out))
    bad = check(out)
    print(f"\n{len(out['rows'])} spline sizes, {len(out['colloc'])} grids in "
          f"{time.perf_counter() - t0:.1f} s: " + ("all claims hold" if not bad else
                                                   "FAILED:\n  " + "\n  ".join(bad)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
