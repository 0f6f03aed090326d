"""The rising camel's initial guess, the paper's (Bobrow et al. 2001, section
3.2): the object's straight line from its start to its goal pose, level, as
a rest-to-rest B-spline of the problem's degree and control points; each of
4 m samples of it moved onto the arms (poe.Model.close_loops on the cut
loop and a loop of the object to its pose on the line, from the previous
sample), and the joints' B-spline fitted to those by least squares, its
end rows the problem's start and goal.

    python3 tools/camel_initial.py [data/problems/rising_camel.toml]

prints the [initial] table to paste into the problem file (without its
[initial] table, the problem's own guess is the joints' straight line
moved onto the loop, which leads Ipopt to a worse optimum: 2.25e4)."""
from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np

import poe
from poe._spline import BSpline
from poe._warm import straight_line_blend

ROOT = Path(__file__).resolve().parents[1]


def object_line_guess(path: Path) -> np.ndarray:
    """The control points (m, 6) of the guess described above."""
    spec = tomllib.loads(path.read_text())
    spec.pop("initial", None)
    p = poe.Problem.from_dict(spec, path.parent, str(path))
    m, degree, model, cut = p.control_points, p.degree, p.model, p.settings.loops[0]
    k = (degree + 1) // 2
    q0, q1 = p.settings.q_start, p.settings.q_end
    height = [float(model.frame_pose(q, "object")[2, 3]) for q in (q0, q1)]
    z = height[0] + straight_line_blend(m, k, k) * (height[1] - height[0])
    B = BSpline(degree, np.eye(m), 1.0).sample(np.linspace(0.0, 1.0, 4 * m))[0]
    q, samples = q0, []
    for h in B @ z:
        pose = np.eye(4)
        pose[2, 3] = h
        on_line = poe.Loop(("object", "floor"), "xz", "y", placements=(None, pose))
        q = model.close_loops(q, [cut, on_line])
        samples.append(q)
    P = np.vstack([np.repeat(q0[None], m - k, 0), np.repeat(q1[None], k, 0)])
    inner = slice(k, m - k)
    rest = np.array(samples) - B[:, :k] @ P[:k] - B[:, m - k:] @ P[m - k:]
    P[inner] = np.linalg.lstsq(B[:, inner], rest, rcond=None)[0]
    return P


def main() -> int:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "data/problems/rising_camel.toml"
    P = object_line_guess(path)
    rows = ",\n".join("    [" + ", ".join(f"{v:.12f}" for v in row) + "]" for row in P)
    print(f"[initial]\ncontrol_points = [\n{rows},\n]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
