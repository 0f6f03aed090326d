#!/usr/bin/env python3
"""Write the URDF models of the paper's robots into data/models/.

Every number comes from docs/model_data.md, which names its sources;
[P] published, [D] arithmetic on published values, [E] estimate.

weightlifter.urdf
    A planar 5R lifter (ankle, knee, hip, shoulder, elbow; all about the
    medio-lateral y axis, motion in the x-z plane), foot fixed to the
    ground. Segment lengths, masses, centres of mass and inertias: the
    worked case of docs/model_data.md section 2 — de Leva (1996), J Biomech
    29:1223, Table 4 (males) [P], scaled to 80 kg, 1.78 m with left and
    right summed [D]. The inertia about the two axes the table does not give
    is taken equal to the transverse one, the longitudinal one a fifth of it
    [E]. Zero angles: standing upright, arms hanging. Torque limits: peak
    isometric torques of Anderson, Madigan & Nussbaum (2007) at 80 kg,
    1.78 m (hip 225, knee 228, ankle 133 N m) [D]; shoulder and elbow from
    the gymnast set times 80/69.6 (146, 117 N m) [E]. A 40 kg barbell (a
    steel bar and plates, 1.31 m apart [E]) is held at the grip, 0.363 m
    from the elbow (MET3).

puma762.urdf
    A Puma 762-class 6R arm: geometry from the modified DH table of the
    Walla Walla Puma 762 (Riley, MathWorks File Exchange #14932) [P]; joint
    ranges (Riley) [P]; speed limits 90 deg/s for joints 1-3 and 180 deg/s
    for 4-6 (Klampt puma760.rob) [P]; masses, centres of mass and inertias
    of the Puma 560 (Corke & Armstrong-Helouvry 1994) scaled by
    s = 1.45 (masses s^3, lengths s, inertias s^5) [E]; torque limits of the
    560 (Armstrong, Khatib & Burdick 1986, Table 7) times s^4 [E]. The
    drive data (armature G^2 J_m, viscous G^2 B and Coulomb |G| Tc friction,
    scaled by s^5, s^4 and s^4) go into the problem files, not the URDF
    (URDF has no armature; <dynamics> keeps the friction).

diver.urdf
    A planar diver (Bobrow et al. 2001, section 3.4) joined to the world by
    three passive joints: x and z translations and the pitch rotation of the
    trunk. Four segments of docs/model_data.md section 3 [D], with the 80 kg,
    1.78 m worked case of section 2: arms (both, straight, shoulder to MET3
    0.366 H = 0.651 m, 9.88 % = 7.90 kg, centre 46.9 % from the shoulder,
    r 27.9 %), trunk+head (hip to shoulder 0.527 m, 40.32 kg, centre
    0.361 m from the hip, 2.20 kg m^2), thighs (0.432 m, 22.66 kg, centre
    0.177 m from the hip, 0.457 kg m^2), shanks+feet (0.450 m to the ankle,
    11.40 % = 9.12 kg, the pointed feet lumped in [E]: centre 0.25 m from the
    knee, 0.15 kg m^2 [E]). Zero angles: stretched, arms overhead. Torque
    limits from the gymnast set times 80/69.6 (shoulder 146, hip 202, knee
    328 N m) [E]; the slide and pitch joints are free (passive, unlimited).

humanoid.urdf
    The upper body of a humanoid like KIST's (Bobrow et al. 2001, section
    3.3; no link data of it were found, docs/model_data.md section 4): a fixed
    pelvis, a 2-DOF waist (pitch, roll) at the omphalion, a 2-DOF neck
    (pitch, yaw) at the cervicale, two 7-DOF arms (shoulder flexion,
    abduction, rotation; elbow; wrist pronation, flexion, deviation). Masses
    and centres of de Leva (1996) [P] at 80 kg, 1.78 m [D]: trunk above the
    waist (upper + middle trunk, 32.29 % = 25.8 kg, 0.395 m), head 5.55 kg,
    upper arms 2.17 kg, forearms 1.30 kg, hands 0.49 kg, radii of gyration
    from the same table [P] (longitudinal ones [E]); shoulder centres 0.36 m
    above the waist and 0.178 m to each side (0.2 H apart) [E]. Limits and
    peak torques human-like [E]: shoulder 120, elbow 80, wrist 20, waist 250,
    neck 30 N m. Zero angles: upright, arms hanging. <visual> primitives for
    poe render [E]: a torso box 0.32 m wide, a head sphere, cylinders for the
    arms, flat boxes for the hands, a pelvis box.

camel.urdf
    The rising camel (Bobrow et al. 2001, section 3.2): two planar 3R arms
    on the floor, 1.6 m apart (arm A on the left), links of 0.7, 0.7 and 0.2 m
    (shoulder to elbow, elbow to wrist, wrist to hand) weighing 8, 6 and 2 kg
    as uniform rods [E], lift a 55 kg object (the paper's mass; a solid box
    0.8 x 0.3 x 0.3 m [E]). The object is fixed to arm A's hand (frame
    "object", at its centre); arm B's hand ("b_hand") holds its right end
    ("object_grasp_b"): the loop that a problem's [[loop]] closes.
    Zero angles: both arms straight up.

planar2r.urdf, planar3r.urdf
    Two planar arms for minimum-effort benchmarks in the vertical plane
    (joints about y, motion in the x-z plane), of an electric arm's
    proportions [E]: links as uniform rods (inertia m l^2 / 12 about the
    centre, a tenth of it about the rod's axis) and a payload at the tip,
    a 1 kg sphere of radius 0.05 m (inertia 2/5 m r^2). 2R: 0.6 and 0.5 m,
    4 and 3 kg, torque limits 80 and 40 N m; 3R: 0.5, 0.4 and 0.3 m, 4, 3
    and 2 kg, 80, 40 and 20 N m (above what holding the arm horizontal
    needs: 48 and 12 N m for the 2R, 63, 24 and 5.9 N m for the 3R). Joint limits +-3.5 rad
    (the shoulder may swing past upright), speeds 6 rad/s. Zero angles:
    hanging straight down.

fourbar.urdf
    A planar crank-rocker four-bar in the x-z plane (joints about y): a
    ground link of 0.6 m between the crank's pivot (the origin) and the
    rocker's, a crank of 0.2 m (1 kg), a coupler of 0.5 m (2 kg) and a rocker
    of 0.4 m (1.5 kg), uniform rods [E] (Grashof: 0.2 + 0.6 <= 0.5 + 0.4, so
    the crank turns fully). The tree is the chain crank-coupler and the
    rocker; the loop is cut where the coupler's end ("coupler_end") meets
    the rocker's ("rocker_end"), a revolute cut (x and z held). Zero angles:
    every link along +x.

fivebar.urdf
    A planar five-bar parallel robot in the x-z plane: two motors on the
    base 0.2 m apart, proximal links of 0.25 m (0.8 kg), distal links of
    0.35 m (0.6 kg) [E], and a 0.5 kg gripper plate ("platform", its frame
    "tool" at the end-effector) hinged to arm A's distal link. The tree is
    arm A (motor_a, elbow_a, wrist) and arm B (motor_b, elbow_b); the loop
    welds the plate to arm B's distal end ("b_tip") in the plane (x, z and
    the rotation about y held): two motors, three passive joints. Zero
    angles: every link along +z.

dual_arm.urdf
    Two UR5-class six-joint arms 0.9 m apart, facing each other, holding a
    box. Geometry and link masses: Universal Robots' published UR5
    kinematics and masses, as in ur_description (shoulder 0.089159 m,
    offsets 0.13585 and 0.1197 m, upper arm 0.425 m, forearm 0.39225 m,
    wrists 0.093, 0.09465 and 0.0823 m; 3.7, 8.393, 2.275, 1.219, 1.219,
    0.1879 kg) [P]; inertias of uniform cylinders of radius 0.06 m along each
    link [E] (ur_description's wrist inertias, 0.22 kg m^2 on a 1.2 kg link,
    are not physical); torque limits 150 N m (base, shoulder, elbow) and 28
    N m (wrists) [P]. The 2 kg box (0.3 x 0.2 x 0.2 m, [E]) is fixed to arm
    A's tool flange ("a_tool", z along the tool axis); arm B's flange
    ("b_tool") holds its far end ("box_grasp_b", z pointing back into the
    box): a 6-D loop. Zero angles: both arms stretched up.

Usage: python3 tools/make_models.py [OUTDIR]   (default data/models)
"""
from __future__ import annotations

import math
import sys
from pathlib import Path
from xml.etree import ElementTree as ET


def inertial(link: ET.Element, mass: float, com: tuple[float, float, float],
             ixx: float, iyy: float, izz: float) -> None:
    el = ET.SubElement(link, "inertial")
    ET.SubElement(el, "origin", xyz=" ".join(f"{v:.6g}" for v in com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=f"{mass:.6g}")
    ET.SubElement(el, "inertia", ixx=f"{ixx:.6g}", ixy="0", ixz="0", iyy=f"{iyy:.6g}",
                  iyz="0", izz=f"{izz:.6g}")


def visual(link: ET.Element, kind: str, size: tuple[float, ...],
           xyz: tuple[float, float, float]) -> None:
    """A <visual> primitive for drawing (poe render): box (x, y, z edges),
    cylinder (radius, length along z) or sphere (radius) [m] at xyz."""
    el = ET.SubElement(link, "visual")
    ET.SubElement(el, "origin", xyz=" ".join(f"{v:.6g}" for v in xyz), rpy="0 0 0")
    names = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}[kind]
    values = [" ".join(f"{v:.6g}" for v in size)] if kind == "box" else \
        [f"{v:.6g}" for v in size]
    ET.SubElement(ET.SubElement(el, "geometry"), kind, dict(zip(names, values)))


def joint(robot: ET.Element, name: str, kind: str, parent: str, child: str,
          xyz: tuple[float, float, float], rpy: tuple[float, float, float] = (0, 0, 0),
          axis: tuple[float, float, float] = (0, 0, 1), limit: tuple[float, ...] | None = None,
          dynamics: tuple[float, float] | None = None) -> None:
    el = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(el, "parent", link=parent)
    ET.SubElement(el, "child", link=child)
    ET.SubElement(el, "origin", xyz=" ".join(f"{v:.6g}" for v in xyz),
                  rpy=" ".join(f"{v:.9g}" for v in rpy))
    if kind != "fixed":
        ET.SubElement(el, "axis", xyz=" ".join(f"{v:g}" for v in axis))
    if limit is not None:
        lo, hi, vel, eff = limit
        ET.SubElement(el, "limit", lower=f"{lo:.6g}", upper=f"{hi:.6g}", velocity=f"{vel:.6g}",
                      effort=f"{eff:.6g}")
    if dynamics is not None:
        ET.SubElement(el, "dynamics", damping=f"{dynamics[0]:.6g}", friction=f"{dynamics[1]:.6g}")


def write(robot: ET.Element, path: Path, comment: str) -> None:
    ET.indent(robot)
    text = ET.tostring(robot, encoding="unicode")
    path.write_text(f'<?xml version="1.0"?>\n<!-- {comment}\n     Generated by '
                    f'tools/make_models.py; edit that, not this. -->\n{text}\n')
    print(f"wrote {path}")


def weightlifter() -> ET.Element:
    robot = ET.Element("robot", name="weightlifter")
    ET.SubElement(robot, "link", name="foot")
    # (name, length, mass, com from the first joint, transverse inertia at the
    # com, direction: +1 up the body, -1 down the arm), docs/model_data.md sec. 2
    segments = [
        ("shanks", 0.450, 6.93, 0.252, 0.085, +1),
        ("thighs", 0.432, 22.66, 0.255, 0.457, +1),
        ("trunk_head", 0.527, 40.32, 0.361, 2.20, +1),
        ("upper_arms", 0.288, 4.34, 0.166, 0.026, -1),
        ("forearms_hands", 0.275, 3.57, 0.186, 0.050, -1),
    ]
    # limits [rad]: a positive angle about +y turns +z toward +x (the front):
    # ankle dorsiflexion, hip flexion are positive; knee flexion, raising the
    # arms forward and elbow flexion are negative [E]
    joints = [("ankle", -0.8, 0.6, 133), ("knee", -2.4, 0.0, 228), ("hip", -0.5, 2.3, 225),
              ("shoulder", -3.2, 1.0, 146), ("elbow", -2.6, 0.0, 117)]
    speed = 12.0  # rad/s: above what a lift needs [E]
    parent, offset = "foot", (0.0, 0.0, 0.0)
    for (name, length, mass, com, inertia, up), (jname, lo, hi, effort) in zip(segments, joints):
        link = ET.SubElement(robot, "link", name=name)
        inertial(link, mass, (0, 0, up * com), inertia, inertia, inertia / 5)
        joint(robot, jname, "revolute", parent, name, offset, axis=(0, 1, 0),
              limit=(lo, hi, speed, effort))
        parent = name
        offset = (0.0, 0.0, up * length)  # the arms hang from the top of the trunk
    # the barbell at the grip (MET3), 0.363 m from the elbow
    bar = ET.SubElement(robot, "link", name="barbell")
    m, half = 40.0, 0.655
    inertial(bar, m, (0, 0, 0), m * half**2 / 3, 0.02 * m * 0.025**2, m * half**2 / 3)
    joint(robot, "grip", "fixed", "forearms_hands", "barbell", (0, 0, -0.363))
    return robot


def camel() -> ET.Element:
    robot = ET.Element("robot", name="camel")
    ET.SubElement(robot, "link", name="floor")
    rods = [(0.7, 8.0), (0.7, 6.0), (0.2, 2.0)]  # length, mass
    for side, x in (("a", -0.8), ("b", 0.8)):
        parent, at = "floor", (x, 0.0, 0.0)
        for k, (name, (length, mass)) in enumerate(zip(("shoulder", "elbow", "wrist"), rods)):
            link = f"{side}{k + 1}"
            body = ET.SubElement(robot, "link", name=link)
            rod = mass * length**2 / 12
            inertial(body, mass, (0, 0, length / 2), rod, rod, mass * 0.03**2 / 2)
            joint(robot, f"{side}_{name}", "revolute", parent, link, at, axis=(0, 1, 0),
                  limit=(-3.1, 3.1, 6.0, 2000.0))
            parent, at = link, (0.0, 0.0, length)
        ET.SubElement(robot, "link", name=f"{side}_hand")
        joint(robot, f"{side}_hand_point", "fixed", parent, f"{side}_hand", at)
    box = ET.SubElement(robot, "link", name="object")
    m, (a, b, c) = 55.0, (0.8, 0.3, 0.3)
    inertial(box, m, (0, 0, 0), m * (b * b + c * c) / 12, m * (a * a + c * c) / 12,
             m * (a * a + b * b) / 12)
    # the object's centre 0.4 m to the right of arm A's hand
    joint(robot, "a_holds_object", "fixed", "a_hand", "object", (0.4, 0.0, 0.0))
    ET.SubElement(robot, "link", name="object_grasp_b")
    joint(robot, "object_right_end", "fixed", "object", "object_grasp_b", (0.4, 0.0, 0.0))
    return robot


def humanoid() -> ET.Element:
    robot = ET.Element("robot", name="humanoid")
    pelvis = ET.SubElement(robot, "link", name="pelvis")
    speed = 6.0  # rad/s [E]
    # what poe render draws of each body [E]: a pelvis and a torso 0.32 m
    # wide, a head 0.2 m across on a neck, arms as cylinders, flat hands
    visual(pelvis, "box", (0.18, 0.30, 0.14), (0, 0, -0.07))
    shapes = {"torso": [("box", (0.20, 0.32, 0.40), (0, 0, 0.20))],
              "head": [("sphere", (0.10,), (0, 0, 0.12)), ("cylinder", (0.05, 0.08), (0, 0, 0.0))],
              "upper_arm": [("cylinder", (0.045, 0.288), (0, 0, -0.144))],
              "forearm": [("cylinder", (0.038, 0.275), (0, 0, -0.1375))],
              "hand": [("box", (0.08, 0.03, 0.15), (0, 0, -0.075))]}

    def massless(name: str) -> None:
        ET.SubElement(robot, "link", name=name)

    def body(name: str, mass: float, com: tuple[float, float, float], length: float,
             r_trans: float, r_long: float) -> None:
        link = ET.SubElement(robot, "link", name=name)
        it, il = mass * (r_trans * length) ** 2, mass * (r_long * length) ** 2
        inertial(link, mass, com, it, it, il)
        for kind, size, xyz in shapes[name.split("_", 1)[1] if name[:2] in ("r_", "l_")
                                      else name]:
            visual(link, kind, size, xyz)

    def rev(name: str, parent: str, child: str, xyz: tuple[float, float, float],
            axis: tuple[float, float, float], lo: float, hi: float, effort: float) -> None:
        joint(robot, name, "revolute", parent, child, xyz, axis=axis,
              limit=(lo, hi, speed, effort))

    # waist: pitch (about y: + leans forward), then roll (about x)
    massless("waist_link")
    rev("waist_pitch", "pelvis", "waist_link", (0, 0, 0), (0, 1, 0), -0.5, 1.2, 250)
    body("torso", 25.8, (0, 0, 0.18), 0.395, 0.40, 0.30)
    rev("waist_roll", "waist_link", "torso", (0, 0, 0), (1, 0, 0), -0.5, 0.5, 250)
    # neck: pitch, then yaw; the head's centre 0.12 m above the cervicale
    massless("neck_link")
    rev("neck_pitch", "torso", "neck_link", (0, 0, 0.42), (0, 1, 0), -0.8, 0.8, 30)
    body("head", 5.55, (0, 0, 0.12), 0.243, 0.315, 0.261)
    rev("neck_yaw", "neck_link", "head", (0, 0, 0), (0, 0, 1), -1.2, 1.2, 30)
    # arms: flexion about -y (+ raises the arm forward), abduction about -x
    # for the right arm and +x for the left (+ raises it sideways), rotation
    # about the arm; elbow flexion about -y; wrist pronation, flexion,
    # deviation
    for side, y, ab in (("r", -0.178, -1.0), ("l", 0.178, 1.0)):
        massless(f"{side}_shoulder_a")
        massless(f"{side}_shoulder_b")
        rev(f"{side}_shoulder_flexion", "torso", f"{side}_shoulder_a", (0, y, 0.36), (0, -1, 0),
            -1.0, 3.1, 120)
        rev(f"{side}_shoulder_abduction", f"{side}_shoulder_a", f"{side}_shoulder_b", (0, 0, 0),
            (ab, 0, 0), -0.4, 3.0, 120)
        body(f"{side}_upper_arm", 2.17, (0, 0, -0.166), 0.288, 0.277, 0.158)
        rev(f"{side}_shoulder_rotation", f"{side}_shoulder_b", f"{side}_upper_arm", (0, 0, 0),
            (0, 0, 1), -1.5, 1.5, 60)
        body(f"{side}_forearm", 1.30, (0, 0, -0.126), 0.275, 0.27, 0.121)
        rev(f"{side}_elbow", f"{side}_upper_arm", f"{side}_forearm", (0, 0, -0.288), (0, -1, 0),
            0.0, 2.6, 80)
        massless(f"{side}_wrist_a")
        massless(f"{side}_wrist_b")
        rev(f"{side}_wrist_pronation", f"{side}_forearm", f"{side}_wrist_a", (0, 0, -0.275),
            (0, 0, 1), -1.5, 1.5, 20)
        rev(f"{side}_wrist_flexion", f"{side}_wrist_a", f"{side}_wrist_b", (0, 0, 0), (0, -1, 0),
            -1.2, 1.2, 20)
        body(f"{side}_hand", 0.49, (0, 0, -0.068), 0.088, 0.57, 0.40)
        rev(f"{side}_wrist_deviation", f"{side}_wrist_b", f"{side}_hand", (0, 0, 0), (ab, 0, 0),
            -0.5, 0.5, 20)
        ET.SubElement(robot, "link", name=f"{side}_grip")
        joint(robot, f"{side}_grip_point", "fixed", f"{side}_hand", f"{side}_grip",
              (0, 0, -0.07))
    return robot


def diver() -> ET.Element:
    robot = ET.Element("robot", name="diver")
    ET.SubElement(robot, "link", name="world")
    ET.SubElement(robot, "link", name="slide_x")  # massless intermediate bodies
    ET.SubElement(robot, "link", name="slide_z")
    big = 1e3  # "unlimited" for the passive joints
    joint(robot, "x", "prismatic", "world", "slide_x", (0, 0, 0), axis=(1, 0, 0),
          limit=(-big, big, big, big))
    joint(robot, "z", "prismatic", "slide_x", "slide_z", (0, 0, 0), axis=(0, 0, 1),
          limit=(-big, big, big, big))
    trunk = ET.SubElement(robot, "link", name="trunk_head")  # origin at the hip
    inertial(trunk, 40.32, (0, 0, 0.361), 2.20, 2.20, 0.44)
    joint(robot, "pitch", "revolute", "slide_z", "trunk_head", (0, 0, 0), axis=(0, 1, 0),
          limit=(-big, big, big, big))
    # (name, joint, parent, joint position in the parent, limits, effort,
    #  mass, centre along the segment (sign: +z up the body, -z down), I)
    L_arm = 0.366 * 1.78
    segments = [
        ("arms", "shoulder", (0, 0, 0.527), (-0.5, 3.3), 146, 7.90, 0.469 * L_arm,
         7.90 * (0.279 * L_arm) ** 2, +1),
        ("thighs", "hip", (0, 0, 0), (-2.7, 0.5), 202, 22.66, 0.177, 0.457, -1),
        ("shanks_feet", "knee", (0, 0, -0.432), (0.0, 2.7), 328, 9.12, 0.25, 0.15, -1),
    ]
    parents = {"arms": "trunk_head", "thighs": "trunk_head", "shanks_feet": "thighs"}
    for name, jname, xyz, (lo, hi), effort, mass, com, inertia, up in segments:
        link = ET.SubElement(robot, "link", name=name)
        inertial(link, mass, (0, 0, up * com), inertia, inertia, inertia / 5)
        joint(robot, jname, "revolute", parents[name], name, xyz, axis=(0, 1, 0),
              limit=(lo, hi, 20.0, effort))
    ET.SubElement(robot, "link", name="hands")  # the tips, for drawing and trails
    joint(robot, "hands_tip", "fixed", "arms", "hands", (0, 0, L_arm))
    ET.SubElement(robot, "link", name="feet")
    joint(robot, "feet_tip", "fixed", "shanks_feet", "feet", (0, 0, -0.45))
    return robot


def puma762() -> ET.Element:
    robot = ET.Element("robot", name="puma762")
    s = math.sqrt((0.650 / 0.4318) * (0.600 / 0.4318))  # 1.45, docs/model_data.md 1c
    base = ET.SubElement(robot, "link", name="base")
    inertial(base, 1.0, (0, 0, 0), 0.01, 0.01, 0.01)
    # modified DH (alpha_{i-1}, a_{i-1}, d_i), Riley's Puma 762, docs/model_data.md 1
    dh = [(0, 0, 0), (-90, 0, 0), (0, 0.650, 0.190), (-90, 0, 0.600), (90, 0, 0), (-90, 0, 0)]
    # Puma 560 link data (Corke): mass, com (link frame), principal inertias
    m560 = [0.0, 17.4, 4.8, 0.82, 0.34, 0.09]
    com560 = [(0, 0, 0), (-0.3638, 0.006, 0.2275), (-0.0203, -0.0141, 0.070), (0, 0.019, 0),
              (0, 0, 0), (0, 0, 0.032)]
    I560 = [(0.35, 0.35, 0.35), (0.13, 0.524, 0.539), (0.066, 0.086, 0.0125),
            (1.8e-3, 1.3e-3, 1.8e-3), (0.3e-3, 0.4e-3, 0.3e-3), (0.15e-3, 0.15e-3, 0.04e-3)]
    # Corke's link 3 moments violate the triangle inequality (0.066 + 0.0125 <
    # 0.086): the smallest is raised to their difference, 0.020 [E]
    I560[2] = (0.066, 0.086, 0.020)
    # link 1 has no mass in the 560 table (only the rotor-side Iyy): 10 kg [E]
    m560[0] = 10.0 / s**3
    effort560 = [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]
    ranges = [(-160, 160), (-200, 20), (-225, 45), (-266, 266), (-100, 100), (-266, 266)]
    speeds = [90, 90, 90, 180, 180, 180]
    parent = "base"
    for i in range(6):
        alpha, a, d = dh[i]
        name = f"link{i + 1}"
        link = ET.SubElement(robot, "link", name=name)
        mass = m560[i] * s**3
        com = tuple(c * s for c in com560[i])
        ixx, iyy, izz = (v * s**5 for v in I560[i])
        inertial(link, mass, com, ixx, iyy, izz)
        # modified DH: Rot_x(alpha) Trans_x(a) Trans_z(d); the joint turns about z
        ca, sa = math.cos(math.radians(alpha)), math.sin(math.radians(alpha))
        xyz = (a, -sa * d, ca * d)
        lo, hi = (math.radians(v) for v in ranges[i])
        joint(robot, f"joint{i + 1}", "revolute", parent, name, xyz,
              rpy=(math.radians(alpha), 0, 0), axis=(0, 0, 1),
              limit=(lo, hi, math.radians(speeds[i]), effort560[i] * s**4))
        parent = name
    # the wrist centre is the origin of frames 4-6; the flange and the payload
    # plate 0.25 m from it along z6 are in the problem file
    ET.SubElement(robot, "link", name="flange")
    joint(robot, "flange_mount", "fixed", "link6", "flange", (0, 0, 0.25))
    return robot


def planar_arm(name: str, rods: list[tuple[float, float, float]]) -> ET.Element:
    """A serial arm of uniform rods (length [m], mass [kg], torque limit
    [N m]) hanging along -z from joints about y, a 1 kg sphere at the tip."""
    robot = ET.Element("robot", name=name)
    ET.SubElement(robot, "link", name="base")
    parent, at = "base", 0.0
    for k, (length, mass, effort) in enumerate(rods, 1):
        link = f"link{k}"
        body = ET.SubElement(robot, "link", name=link)
        rod = mass * length**2 / 12
        inertial(body, mass, (0, 0, -length / 2), rod, rod, rod / 10)
        joint(robot, f"joint{k}", "revolute", parent, link, (0, 0, -at if at else 0.0),
              axis=(0, 1, 0),
              limit=(-3.5, 3.5, 6.0, effort))
        parent, at = link, length
    tip = ET.SubElement(robot, "link", name="tip")
    ball = 2 / 5 * 1.0 * 0.05**2
    inertial(tip, 1.0, (0, 0, 0), ball, ball, ball)
    joint(robot, "tip_mount", "fixed", parent, "tip", (0, 0, -at))
    return robot


def rod(robot: ET.Element, name: str, mass: float, length: float, along: int,
        radius: float = 0.02) -> None:
    """A link that is a uniform rod (a cylinder of `radius`) from its
    origin along axis `along` (0 x, 1 y, 2 z)."""
    link = ET.SubElement(robot, "link", name=name)
    transverse = mass * (3 * radius**2 + length**2) / 12
    moments = [transverse] * 3
    moments[along] = mass * radius**2 / 2
    com = [0.0, 0.0, 0.0]
    com[along] = length / 2
    inertial(link, mass, (com[0], com[1], com[2]), *moments)


def frame(robot: ET.Element, name: str, parent: str, xyz: tuple[float, float, float],
          rpy: tuple[float, float, float] = (0, 0, 0)) -> None:
    """A massless frame fixed to `parent`."""
    ET.SubElement(robot, "link", name=name)
    joint(robot, f"{name}_mount", "fixed", parent, name, xyz, rpy=rpy)


def fourbar() -> ET.Element:
    robot = ET.Element("robot", name="fourbar")
    ET.SubElement(robot, "link", name="ground")
    y = (0, 1, 0)
    rod(robot, "crank", 1.0, 0.2, 0)
    joint(robot, "crank_joint", "revolute", "ground", "crank", (0, 0, 0), axis=y,
          limit=(-20.0, 20.0, 20.0, 50.0))
    rod(robot, "coupler", 2.0, 0.5, 0)
    joint(robot, "coupler_joint", "revolute", "crank", "coupler", (0.2, 0, 0), axis=y,
          limit=(-3.1, 3.1, 40.0, 50.0))
    frame(robot, "coupler_end", "coupler", (0.5, 0, 0))
    rod(robot, "rocker", 1.5, 0.4, 0)
    joint(robot, "rocker_joint", "revolute", "ground", "rocker", (0.6, 0, 0), axis=y,
          limit=(-3.1, 3.1, 40.0, 50.0))
    frame(robot, "rocker_end", "rocker", (0.4, 0, 0))
    return robot


def fivebar() -> ET.Element:
    robot = ET.Element("robot", name="fivebar")
    ET.SubElement(robot, "link", name="base")
    y = (0, 1, 0)
    for side, x in (("a", -0.1), ("b", 0.1)):
        rod(robot, f"{side}_proximal", 0.8, 0.25, 2)
        joint(robot, f"motor_{side}", "revolute", "base", f"{side}_proximal", (x, 0, 0), axis=y,
              limit=(-2.5, 2.5, 10.0, 6.0))
        rod(robot, f"{side}_distal", 0.6, 0.35, 2)
        joint(robot, f"elbow_{side}", "revolute", f"{side}_proximal", f"{side}_distal",
              (0, 0, 0.25), axis=y, limit=(-3.0, 3.0, 20.0, 6.0))
    plate = ET.SubElement(robot, "link", name="platform")
    inertial(plate, 0.5, (0, 0, 0), 5e-4, 5e-4, 5e-4)
    joint(robot, "wrist", "revolute", "a_distal", "platform", (0, 0, 0.35), axis=y,
          limit=(-3.1, 3.1, 20.0, 6.0))
    frame(robot, "tool", "platform", (0, 0, 0))
    frame(robot, "b_tip", "b_distal", (0, 0, 0.35))
    return robot


def dual_arm() -> ET.Element:
    robot = ET.Element("robot", name="dual_arm")
    ET.SubElement(robot, "link", name="world")
    half_pi = math.pi / 2
    # (joint, parent origin xyz, rpy, axis, limit [N m]); link (mass, length, axis of the rod)
    chain = [("shoulder_pan", (0, 0, 0.089159), (0, 0, 0), (0, 0, 1), 150.0),
             ("shoulder_lift", (0, 0.13585, 0), (0, half_pi, 0), (0, 1, 0), 150.0),
             ("elbow", (0, -0.1197, 0.425), (0, 0, 0), (0, 1, 0), 150.0),
             ("wrist_1", (0, 0, 0.39225), (0, half_pi, 0), (0, 1, 0), 28.0),
             ("wrist_2", (0, 0.093, 0), (0, 0, 0), (0, 0, 1), 28.0),
             ("wrist_3", (0, 0, 0.09465), (0, 0, 0), (0, 1, 0), 28.0)]
    links = [("shoulder", 3.7, 0.1, 2), ("upper_arm", 8.393, 0.425, 2), ("forearm", 2.275, 0.39225, 2),
             ("wrist_1", 1.219, 0.093, 1), ("wrist_2", 1.219, 0.09465, 2), ("wrist_3", 0.1879, 0.0823, 1)]
    for side, x, yaw in (("a", -0.45, 0.0), ("b", 0.45, math.pi)):
        ET.SubElement(robot, "link", name=f"{side}_base")
        joint(robot, f"{side}_mount", "fixed", "world", f"{side}_base", (x, 0, 0), rpy=(0, 0, yaw))
        parent = f"{side}_base"
        for (jname, xyz, rpy, axis, effort), (lname, mass, length, along) in zip(chain, links):
            rod(robot, f"{side}_{lname}", mass, length, along, radius=0.06)
            joint(robot, f"{side}_{jname}", "revolute", parent, f"{side}_{lname}", xyz, rpy=rpy,
                  axis=axis, limit=(-2 * math.pi, 2 * math.pi, 3.15, effort))
            parent = f"{side}_{lname}"
        # the flange: z along the tool axis (wrist 3's y)
        frame(robot, f"{side}_tool", parent, (0, 0.0823, 0), rpy=(-half_pi, 0, 0))
    box = ET.SubElement(robot, "link", name="box")
    m, (a, b, c) = 2.0, (0.2, 0.2, 0.3)  # c along the tool axis
    inertial(box, m, (0, 0, 0), m * (b * b + c * c) / 12, m * (a * a + c * c) / 12,
             m * (a * a + b * b) / 12)
    joint(robot, "a_holds_box", "fixed", "a_tool", "box", (0, 0, c / 2))
    frame(robot, "box_grasp_b", "box", (0, 0, c / 2), rpy=(math.pi, 0, 0))
    return robot


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "data/models")
    out.mkdir(parents=True, exist_ok=True)
    write(weightlifter(), out / "weightlifter.urdf",
          "Planar 5R weightlifter, 80 kg, 1.78 m (de Leva 1996 via docs/model_data.md), "
          "40 kg barbell.")
    write(camel(), out / "camel.urdf",
          "The rising camel: two planar 3R arms and a 55 kg object, a closed chain cut at arm "
          "B's hand (see tools/make_models.py).")
    write(humanoid(), out / "humanoid.urdf",
          "Humanoid upper body, 18 DOF (2 waist, 2 neck, 2 x 7 arms); de Leva segments at "
          "80 kg, 1.78 m (see tools/make_models.py).")
    write(diver(), out / "diver.urdf",
          "Planar diver on three passive joints (x, z, pitch); segments from "
          "docs/model_data.md section 3 (see tools/make_models.py).")
    write(puma762(), out / "puma762.urdf",
          "Puma 762-class arm: Riley's 762 geometry, Puma 560 inertias scaled by 1.45 "
          "(see tools/make_models.py for every source and estimate).")
    write(planar_arm("planar2r", [(0.6, 4.0, 30.0), (0.5, 3.0, 15.0)]), out / "planar2r.urdf",
          "Planar 2R arm in the vertical plane, uniform rods and a 1 kg tip payload "
          "(see tools/make_models.py).")
    write(planar_arm("planar3r", [(0.5, 4.0, 40.0), (0.4, 3.0, 20.0), (0.3, 2.0, 8.0)]),
          out / "planar3r.urdf",
          "Planar 3R arm in the vertical plane, uniform rods and a 1 kg tip payload "
          "(see tools/make_models.py).")
    write(planar_arm("planar5r", [(0.4, 3.0, 50.0), (0.35, 2.5, 25.0), (0.3, 2.0, 12.0),
                                  (0.25, 1.5, 6.0), (0.2, 1.0, 3.0)]),
          out / "planar5r.urdf",
          "Planar 5R arm in the vertical plane, uniform rods and a 1 kg tip payload "
          "(see tools/make_models.py).")
    write(fourbar(), out / "fourbar.urdf",
          "Planar crank-rocker four-bar, cut at the coupler-rocker joint (see "
          "tools/make_models.py).")
    write(fivebar(), out / "fivebar.urdf",
          "Planar five-bar parallel robot: two motors, three passive joints, one loop (see "
          "tools/make_models.py).")
    write(dual_arm(), out / "dual_arm.urdf",
          "Two UR5-class arms holding a 2 kg box, a 6-D loop (see tools/make_models.py).")


if __name__ == "__main__":
    main()
