"""The URDF loader: what it accepts (conventions, defaults, limits) and every
way a URDF can be bad, each a poe.ModelError whose message names the
problem and where it is."""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import poe
from poe._poe_cffi import lib

MAX = lib.POE_MAX_JOINTS  # of this build of the extension
INERTIA = '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>'


def link(name: str, inertial: str = f'<mass value="1"/>{INERTIA}') -> str:
    body = f"<inertial>{inertial}</inertial>" if inertial else ""
    return f'<link name="{name}">{body}</link>\n'


def joint(name: str, parent: str, child: str, jtype: str = "revolute", extra: str = "") -> str:
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{extra}</joint>\n')


def robot(*parts: str) -> str:
    return '<?xml version="1.0"?>\n<robot name="t">\n' + "".join(parts) + "</robot>\n"


def one_link(mass: float, ixx: float, ixy: float, ixz: float, iyy: float, iyz: float,
             izz: float) -> str:
    """A base and one link "a" of the given inertial on a revolute joint "j"."""
    return robot(link("base", ""), link("a", f'<mass value="{mass}"/><inertia ixx="{ixx}" '
                                             f'ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" '
                                             f'iyz="{iyz}" izz="{izz}"/>'),
                 joint("j", "base", "a"))


def one_joint(extra: str) -> str:
    """A base and one link "a" on a revolute joint "j" with `extra` elements."""
    return robot(link("base", ""), link("a"), joint("j", "base", "a", extra=extra))


CHAIN = robot(link("base", ""), link("a"), link("b"), joint("j1", "base", "a"),
              joint("j2", "a", "b", extra='<origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>'))


def load(text: str) -> poe.Model:
    return poe.Model.from_urdf_string(text)


# ----------------------------------------------------------------- accepted

def test_chain_loads() -> None:
    m = load(CHAIN)
    assert m.nq == 2 and m.joint_names == ("j1", "j2")
    assert m.link_names == ("base", "a", "b")
    assert m.name == "t"


def test_default_axis_is_x_and_axis_is_normalized() -> None:
    a = load(robot(link("base", ""), link("a"), joint("j", "base", "a")))
    b = load(one_joint('<axis xyz="3 0 0"/>'))
    c = load(one_joint('<axis xyz="1 0 0"/>'))
    q = np.array([0.7])
    for m in (a, b):
        np.testing.assert_array_equal(m.frame_pose(q, "a"), c.frame_pose(q, "a"))
    R = c.frame_pose(q, "a")[:3, :3]
    np.testing.assert_allclose(R, [[1, 0, 0], [0, math.cos(0.7), -math.sin(0.7)],
                                   [0, math.sin(0.7), math.cos(0.7)]], atol=1e-15)


def test_origin_rpy_is_fixed_axis_xyz() -> None:
    """URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), then the joint motion."""
    r, p, y = 0.3, -0.4, 1.1
    m = load(robot(link("base", ""), link("a"),
                   joint("j", "base", "a", extra=f'<origin xyz="1 2 3" rpy="{r} {p} {y}"/>')))

    def rot(axis: int, t: float) -> np.ndarray:
        c, s = math.cos(t), math.sin(t)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        R = np.eye(3)
        R[i, i] = R[j, j] = c
        R[i, j], R[j, i] = -s, s
        return R

    H = m.frame_pose(np.zeros(1), "a")
    np.testing.assert_allclose(H[:3, :3], rot(2, y) @ rot(1, p) @ rot(0, r), atol=1e-15)
    np.testing.assert_allclose(H[:3, 3], [1, 2, 3])
    H = m.frame_pose(np.array([0.5]), "a")  # the joint turns about the child frame's x
    np.testing.assert_allclose(H[:3, :3], rot(2, y) @ rot(1, p) @ rot(0, r) @ rot(0, 0.5),
                               atol=1e-15)


def test_limits_and_dynamics_kept() -> None:
    m = load(robot(
        link("base", ""), link("a"), link("b"), link("c"), link("d"),
        joint("rev", "base", "a", extra='<limit lower="-1" upper="2" velocity="3" effort="4"/>'
                                        '<dynamics damping="0.5" friction="0.25"/>'),
        joint("cont", "a", "b", "continuous",
              extra='<limit lower="-1" upper="1" velocity="5" effort="6"/>'),
        joint("pri", "b", "c", "prismatic", extra='<limit lower="0" upper="0.2" velocity="0" '
                                                  'effort="0"/><dynamics damping="2"/>'),
        joint("free", "c", "d")))
    inf = math.inf
    np.testing.assert_array_equal(m.lower, [-1, -inf, 0, -inf])
    np.testing.assert_array_equal(m.upper, [2, inf, 0.2, inf])
    np.testing.assert_array_equal(m.velocity_limit, [3, 5, inf, inf])   # 0 means "none"
    np.testing.assert_array_equal(m.effort_limit, [4, 6, inf, inf])
    np.testing.assert_array_equal(m.damping, [0.5, 0, 2, 0])
    np.testing.assert_array_equal(m.friction, [0.25, 0, 0, 0])
    assert m.joint_types == ("revolute", "continuous", "prismatic", "revolute")


def test_limit_without_position_bounds_follows_the_spec() -> None:
    """URDF: lower and upper default to 0 when <limit> is given without them."""
    m = load(robot(link("base", ""), link("a"),
                   joint("j", "base", "a", extra='<limit effort="1" velocity="1"/>')))
    assert m.lower[0] == 0 and m.upper[0] == 0


def test_damping_is_not_in_inverse_dynamics() -> None:
    plain = load(CHAIN)
    damped = load(CHAIN.replace('<axis xyz="0 1 0"/>',
                                '<axis xyz="0 1 0"/><dynamics damping="10" friction="3"/>'))
    q = np.array([0.1, 0.2]), np.array([1.0, -2.0]), np.array([0.3, 0.4])
    np.testing.assert_array_equal(plain.inverse_dynamics(*q), damped.inverse_dynamics(*q))
    np.testing.assert_array_equal(damped.damping, [0, 10])


def test_fixed_links_merge_into_parent_and_stay_frames() -> None:
    """A body on a fixed joint adds its inertia to its parent link; its frame
    moves with that link."""
    split = load(robot(link("base", ""), link("a", '<mass value="1"/>' + INERTIA),
                       link("tip", '<origin xyz="0.3 0 0"/><mass value="2"/>' + INERTIA),
                       joint("j", "base", "a", extra='<axis xyz="0 0 1"/>'),
                       joint("weld", "a", "tip", "fixed",
                             extra='<origin xyz="0 0.5 0" rpy="0 0 0.3"/>')))
    assert split.nq == 1 and split.link_names == ("base", "a", "tip")
    # The same body as one link: com, mass and inertia of the union.
    R = np.array([[math.cos(0.3), -math.sin(0.3), 0], [math.sin(0.3), math.cos(0.3), 0],
                  [0, 0, 1]])
    c_tip = np.array([0, 0.5, 0]) + R @ np.array([0.3, 0, 0])
    I1 = np.diag([0.02, 0.03, 0.04])
    I2 = R @ I1 @ R.T
    com = (0 * 1 + c_tip * 2) / 3

    def shifted(Ic: np.ndarray, m: float, c: np.ndarray) -> np.ndarray:
        d = c - com
        return Ic + m * (d @ d * np.eye(3) - np.outer(d, d))

    Ic = shifted(I1, 1, np.zeros(3)) + shifted(I2, 2, c_tip)
    f = [repr(float(x)) for x in (*com, Ic[0, 0], Ic[0, 1], Ic[0, 2], Ic[1, 1], Ic[1, 2],
                                  Ic[2, 2])]
    merged = load(robot(link("base", ""), link(
        "a", f'<origin xyz="{f[0]} {f[1]} {f[2]}"/><mass value="3"/>'
             f'<inertia ixx="{f[3]}" ixy="{f[4]}" ixz="{f[5]}" iyy="{f[6]}" iyz="{f[7]}" '
             f'izz="{f[8]}"/>'),
        joint("j", "base", "a", extra='<axis xyz="0 0 1"/>')))
    merged.gravity = split.gravity = [0.0, -9.81, 0.0]
    q, qd, qdd = np.array([0.4]), np.array([1.5]), np.array([-0.7])
    np.testing.assert_allclose(split.inverse_dynamics(q, qd, qdd),
                               merged.inverse_dynamics(q, qd, qdd), rtol=1e-12)
    H = split.frame_pose(q, "tip")
    np.testing.assert_allclose(H, split.frame_pose(q, "a") @ np.block(
        [[R, np.array([[0], [0.5], [0]])], [np.zeros((1, 3)), np.ones((1, 1))]]), atol=1e-15)


def test_links_fixed_to_the_base_are_frames_and_carry_nothing() -> None:
    m = load(robot(link("world", ""), link("base"), link("a"),
                   joint("mount", "world", "base", "fixed", extra='<origin xyz="0 0 1"/>'),
                   joint("j", "base", "a")))
    assert m.nq == 1
    np.testing.assert_array_equal(m.frame_pose(np.zeros(1), "base")[:3, 3], [0, 0, 1])
    np.testing.assert_array_equal(m.frame_pose(np.zeros(1), "world"), np.eye(4))
    np.testing.assert_array_equal(m.jacobian(np.zeros(1), "base"), np.zeros((6, 1)))


def test_visual_collision_and_unknown_elements_are_ignored() -> None:
    text = CHAIN.replace(
        '<link name="a">',
        '<link name="a"><visual><geometry><mesh filename="package://x/y.stl"/></geometry>'
        '</visual><collision><geometry><box size="1 1 1"/></geometry></collision>')
    text = text.replace("</robot>", '<transmission name="t"><joint name="j1"/></transmission>'
                                    '<gazebo reference="a"/><material name="m"/></robot>')
    np.testing.assert_array_equal(load(text).mass_matrix(np.zeros(2)),
                                  load(CHAIN).mass_matrix(np.zeros(2)))


def test_from_urdf_reads_a_file(tmp_path: Path) -> None:
    path = tmp_path / "chain.urdf"
    path.write_text(CHAIN)
    m = poe.Model.from_urdf(path)
    assert m.joint_names == ("j1", "j2") and str(path) in repr(m)
    assert poe.Model.from_urdf(str(path)).nq == 2


def test_model_cannot_be_built_directly() -> None:
    with pytest.raises(TypeError, match="from_urdf"):
        poe.Model()


# ------------------------------------------------------------------ refused

BAD = {
    "syntax error": (robot(link("base", ""), "<link name='a'>"), r"not well-formed XML.*line"),
    "not a robot": ('<?xml version="1.0"?><model name="x"/>', r"root element is <model>"),
    "xacro": ('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="x">'
              '<xacro:macro name="m"/></robot>', r"xacro"),
    "no link": (robot(), r"no <link>"),
    "link without name": (robot("<link/>"), r"<link> without a name"),
    "duplicate link": (robot(link("base", ""), link("a"), link("a"), joint("j", "base", "a")),
                       r"link 'a' defined twice"),
    "duplicate joint": (robot(link("base", ""), link("a"), link("b"), joint("j", "base", "a"),
                              joint("j", "a", "b")), r"joint 'j' defined twice"),
    "unknown parent": (robot(link("base", ""), link("a"), joint("j", "nope", "a")),
                       r"joint 'j': parent link 'nope' is not defined"),
    "unknown child": (robot(link("base", ""), link("a"), joint("j", "base", "nope")),
                      r"joint 'j': child link 'nope' is not defined"),
    "missing parent": (robot(link("base", ""), link("a"),
                             '<joint name="j" type="fixed"><child link="a"/></joint>'),
                       r"joint 'j': missing <parent>"),
    "no type": (robot(link("base", ""), link("a"),
                      '<joint name="j"><parent link="base"/><child link="a"/></joint>'),
                r"joint 'j' has no type"),
    "self loop": (robot(link("base", ""), link("a"), joint("j", "base", "a"),
                        joint("k", "a", "a")), r"joint 'k': link 'a' is its own parent"),
    "cycle without root": (robot(link("a"), link("b"), joint("j", "a", "b"), joint("k", "b", "a")),
                           r"the joints form a cycle.*no root"),
    "cycle beside the tree": (robot(link("base", ""), link("a"), link("b"), link("c"),
                                    joint("j", "base", "a"), joint("k", "b", "c"),
                                    joint("l", "c", "b")),
                              r"the joints form a cycle: '(b|c)' <- '(b|c)' <- '(b|c)'"),
    "two parents": (robot(link("base", ""), link("a"), link("b"), joint("j", "base", "a"),
                          joint("k", "base", "b"), joint("l", "a", "b")),
                    r"link 'b' is the child of two joints, 'k' .* and 'l'"),
    "several roots": (robot(link("base", ""), link("a"), link("other"), link("b"),
                            joint("j", "base", "a"), joint("k", "other", "b")),
                      r"several root links \('base', 'other'\)"),
    "floating joint": (robot(link("base", ""), link("a"), joint("j", "base", "a", "floating")),
                       r"joint 'j': joint type 'floating' is not supported"),
    "planar joint": (robot(link("base", ""), link("a"), joint("j", "base", "a", "planar")),
                     r"joint 'j': joint type 'planar' is not supported"),
    "unknown joint type": (robot(link("base", ""), link("a"), joint("j", "base", "a", "ball")),
                           r"joint 'j': unknown joint type 'ball'"),
    "negative mass": (robot(link("base", ""), link("a", f'<mass value="-1"/>{INERTIA}'),
                            joint("j", "base", "a")), r"link 'a': negative mass -1"),
    "missing mass": (robot(link("base", ""), link("a", INERTIA), joint("j", "base", "a")),
                     r"link 'a' <inertial>: missing <mass>"),
    "missing inertia attribute": (robot(link("base", ""),
                                        link("a", '<mass value="1"/><inertia ixx="1" iyy="1" '
                                                  'izz="1"/>'), joint("j", "base", "a")),
                                  r"link 'a' <inertial>: <inertia> has no 'ixy' attribute"),
    "bad number count": (robot(link("base", ""), link("a"),
                               joint("j", "base", "a", extra='<origin xyz="1 2"/>')),
                         r"joint 'j': <origin xyz=\"1 2\"> needs 3 numbers, got 2"),
    "not a number": (robot(link("base", ""), link("a"),
                           joint("j", "base", "a", extra='<origin rpy="0 zero 0"/>')),
                     r"joint 'j': <origin rpy=\"0 zero 0\">: 'zero' is not a number"),
    "not finite": (robot(link("base", ""), link("a", f'<mass value="nan"/>{INERTIA}'),
                         joint("j", "base", "a")), r"link 'a' <inertial>: <mass value=\"nan\"> "
                                                   r"is not finite"),
    "zero axis": (robot(link("base", ""), link("a"),
                        joint("j", "base", "a", extra='<axis xyz="0 0 0"/>')),
                  r"joint 'j': zero axis"),
    "two origins": (robot(link("base", ""), link("a"),
                          joint("j", "base", "a", extra='<origin xyz="0 0 1"/><origin/>')),
                    r"joint 'j': more than one <origin>"),
    "lower above upper": (robot(link("base", ""), link("a"), joint(
        "j", "base", "a", extra='<limit lower="1" upper="-1" velocity="1" effort="1"/>')),
        r"joint 'j': lower limit 1 > upper limit -1"),
    "negative velocity limit": (robot(link("base", ""), link("a"), joint(
        "j", "base", "a", extra='<limit lower="-1" upper="1" velocity="-2" effort="1"/>')),
        r"joint 'j': negative velocity limit -2"),
    "negative effort limit": (robot(link("base", ""), link("a"), joint(
        "j", "base", "a", extra='<limit lower="-1" upper="1" velocity="2" effort="-1"/>')),
        r"joint 'j': negative effort limit -1"),
    "negative damping": (robot(link("base", ""), link("a"), joint(
        "j", "base", "a", extra='<dynamics damping="-1"/>')), r"joint 'j': negative damping"),
    "only fixed joints": (robot(link("base", ""), link("a"), joint("j", "base", "a", "fixed")),
                          r"no revolute, continuous or prismatic joint"),
    "too many joints": (robot(link("base", ""), *[link(f"l{i}") for i in range(MAX + 1)],
                              joint("j0", "base", "l0"),
                              *[joint(f"j{i}", f"l{i - 1}", f"l{i}") for i in range(1, MAX + 1)]),
                        rf"{MAX + 1} joints, more than POE_MAX_JOINTS = {MAX}"),
}


# An inertia no rigid body has: replaced by the nearest physical one (the
# principal moments projected onto the cone l_i <= l_j + l_k), with a
# warning naming the link; the model uses the replacement.
NON_PHYSICAL = {
    "negative moment": ((1, -0.1, 0, 0, 0.1, 0, 0.1), "not positive semidefinite"),
    "indefinite": ((1, 0.1, 0.5, 0, 0.1, 0, 0.1), "not positive semidefinite"),
    "triangle inequality": ((1, 1, 0, 0, 1, 0, 3), "triangle inequality"),
    "massless with inertia": ((0, 0.02, 0, 0, 0.03, 0, 0.04), "massless link"),
}


@pytest.mark.parametrize("case", list(NON_PHYSICAL))
def test_non_physical_inertia_is_replaced_by_the_nearest_physical(case: str) -> None:
    (mass, *tensor), why = NON_PHYSICAL[case]
    with pytest.warns(poe.ModelWarning, match=rf"<string>, line 4: link 'a': .*{why}.* nearest "
                                              r"physical inertia"):
        m = load(one_link(mass, *tensor))
    new = m.regularized_inertias["a"]
    assert list(m.regularized_inertias) == ["a"]
    I = np.array([[new[0], new[1], new[2]], [new[1], new[3], new[4]], [new[2], new[4], new[5]]])
    given = np.array([[tensor[0], tensor[1], tensor[2]], [tensor[1], tensor[3], tensor[4]],
                      [tensor[2], tensor[4], tensor[5]]])
    w = np.linalg.eigvalsh(I)
    assert w.min() >= -1e-15 and w[2] <= w[0] + w[1] + 1e-15, f"not physical: moments {w}"
    if mass == 0:
        assert new == (0.0,) * 6
    else:  # nearer than any other physical tensor of these axes tried
        rng = np.random.default_rng(1)
        V = np.linalg.eigh(given)[1]
        for _ in range(2000):
            l = rng.uniform(0, 2 * np.abs(w).max() + 1, 3)
            if l.max() <= l.sum() - l.max():
                assert np.linalg.norm((V * l) @ V.T - given) >= np.linalg.norm(I - given) - 1e-12
    # the model runs on the replacement: the same as a URDF that gives it
    written = load(one_link(mass, *new))
    q, qd, qdd = np.array([0.4]), np.array([-1.0]), np.array([2.0])
    np.testing.assert_allclose(m.inverse_dynamics(q, qd, qdd),
                               written.inverse_dynamics(q, qd, qdd), rtol=1e-14, atol=1e-15)


def test_inertias_that_move_nothing_are_not_checked() -> None:
    """The base's inertia, and that of links fixed to it, take no part in a
    fixed-base model: no warning, whatever they are."""
    bad = '<mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/>'
    text = robot(link("base", bad), link("plate", bad), link("a"), joint("f", "base", "plate",
                                                                          "fixed"),
                 joint("j", "plate", "a"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = load(text)
    assert m.regularized_inertias == {}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_urdf_raises_model_error(case: str) -> None:
    text, message = BAD[case]
    with pytest.raises(poe.ModelError, match=message) as info:
        load(text)
    assert isinstance(info.value, ValueError)


def test_messages_give_the_line() -> None:
    text = robot(link("base", ""), link("a"), joint("j", "base", "nope"))
    with pytest.raises(poe.ModelError, match=r"<string>, line 5: joint 'j'"):
        load(text)
    with pytest.raises(poe.ModelError, match=r"my.urdf, line 5: joint 'j'"):
        poe.Model.from_urdf_string(text, source="my.urdf")


def test_missing_file_raises_model_error(tmp_path: Path) -> None:
    missing = tmp_path / "missing.urdf"
    with pytest.raises(poe.ModelError, match=r"cannot read URDF file .*missing\.urdf: No such "
                                             r"file"):
        poe.Model.from_urdf(missing)
    with pytest.raises(poe.ModelError, match=r"cannot read URDF file"):
        poe.Model.from_urdf(tmp_path)  # a directory


def test_bad_file_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(robot(link("base", ""), link("a", f'<mass value="-2"/>{INERTIA}'),
                          joint("j", "base", "a")))
    with pytest.raises(poe.ModelError, match=rf"{path}, line 4: link 'a': negative mass"):
        poe.Model.from_urdf(path)
