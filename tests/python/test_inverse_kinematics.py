"""Model.inverse_kinematics (damped least squares on the POE Jacobian,
bindings/python/poe/_ik.py): targets made by forward kinematics of random
joint positions within the limits of UR5 and Panda (mimic fingers
included), reached from other random positions; position targets of a
point on a link; the joint limits held; unreachable targets and bad
arguments."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Tuple

import numpy as np
import pytest

import poe

ARMS = [("ur_description/urdf/ur5_robot.urdf", "tool0"),
        ("panda_description/urdf/panda.urdf", "panda_hand")]


def box(model: poe.Model) -> Tuple[np.ndarray, np.ndarray]:
    return (np.where(np.isfinite(model.lower), model.lower, -np.pi),
            np.where(np.isfinite(model.upper), model.upper, np.pi))


@pytest.mark.parametrize("rel,link", ARMS, ids=["ur5", "panda"])
def test_reaches_poses_made_by_forward_kinematics(robots: Path, rel: str, link: str) -> None:
    model = poe.Model.from_urdf(robots / rel)
    lo, hi = box(model)
    rng = np.random.default_rng(11)
    for k in range(25):
        target = model.frame_pose(rng.uniform(lo, hi), link)
        q0 = rng.uniform(lo, hi)
        r = model.inverse_kinematics(link, target, q0)
        assert r.success and r.status == "converged", f"target {k}: {r}"
        H = model.frame_pose(r.q, link)
        off = np.max(np.abs(H - target))
        assert off < 1e-9, f"target {k}: pose off by {off:.2e}"
        assert np.all(r.q >= model.lower) and np.all(r.q <= model.upper), f"target {k}: limits"
        assert r.position_error <= 1e-10 and r.rotation_error <= 1e-10


def test_position_target_of_a_point(robots: Path) -> None:
    model = poe.Model.from_urdf(robots / ARMS[0][0])
    lo, hi = box(model)
    rng = np.random.default_rng(12)
    point = np.array([0.0, 0.05, 0.1])
    for _ in range(10):
        qt = rng.uniform(lo, hi)
        H = model.frame_pose(qt, "tool0")
        target = H[:3, :3] @ point + H[:3, 3]
        r = model.inverse_kinematics("tool0", target, np.zeros(model.nq), point=point)
        H = model.frame_pose(r.q, "tool0")
        assert r.success and r.rotation_error == 0.0
        assert np.linalg.norm(H[:3, :3] @ point + H[:3, 3] - target) < 1e-10


def test_joint_limits_are_held(robots: Path) -> None:
    """A target UR5 reaches only with its elbow at +-1.2 rad, for an arm
    whose elbow is limited to [-0.5, 0.5]: IK keeps within the limit and
    says it did not get there."""
    text = (robots / ARMS[0][0]).read_text()
    model = poe.Model.from_urdf_string(text)
    target = model.frame_pose(np.array([0.3, -1.0, 1.2, -0.5, 0.8, 0.2]), "tool0")
    start = text.index('<joint name="elbow_joint"')
    end = text.index("</joint>", start)
    elbow = re.sub(r'lower="[^"]*" upper="[^"]*"', 'lower="-0.5" upper="0.5"', text[start:end])
    tight = poe.Model.from_urdf_string(text[:start] + elbow + text[end:])
    assert tight.upper[tight.joint_names.index("elbow_joint")] == 0.5
    r = tight.inverse_kinematics("tool0", target, np.zeros(6), restarts=3)
    assert np.all(r.q >= tight.lower) and np.all(r.q <= tight.upper)
    assert not r.success and r.status in ("stalled", "max_iterations")
    assert r.position_error + r.rotation_error > 1e-3


def test_unreachable_and_bad_targets(ur5: poe.Model) -> None:
    r = ur5.inverse_kinematics("tool0", [3.0, 0.0, 0.0], np.zeros(6), restarts=2)
    assert not r.success and r.position_error > 1.5  # UR5 reaches about 0.85 m
    with pytest.raises(ValueError, match=r"pose: shape \(2,\), expected \(4, 4\)"):
        ur5.inverse_kinematics("tool0", [1.0, 2.0], np.zeros(6))
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(ValueError, match="not a rotation matrix"):
        ur5.inverse_kinematics("tool0", bad, np.zeros(6))
    with pytest.raises(ValueError, match=r"q0: shape \(5,\)"):
        ur5.inverse_kinematics("tool0", np.eye(4), np.zeros(5))
    with pytest.raises(KeyError, match="no link named 'hand'"):
        ur5.inverse_kinematics("hand", np.eye(4), np.zeros(6))
