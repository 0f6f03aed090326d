"""Drawing a Scene (OpenCV): the ground, the figure (its bodies, sticks,
joints, held objects and payload, nearest last), the problem's marks and
the text."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Tuple

import numpy as np

from ._marks import Mark
from ._scene import ONE, SHIFT, Camera, Scene, Stage

__all__ = ["BODY", "GROUND", "HELD", "INK", "JOINT", "LINK", "MARK", "PAYLOAD", "TRAIL", "Style",
           "draw_figure", "draw_ground", "draw_marks", "pixels", "text"]

BGR = Tuple[int, int, int]
# Colours (BGR): sticks and bodies by side (0 middle, -1 right, +1 left)
INK: BGR = (40, 40, 40)
LINK: Dict[int, BGR] = {0: (170, 100, 30), -1: (55, 70, 205), 1: (130, 150, 30)}
BODY: Dict[int, BGR] = {0: (206, 190, 176), -1: (150, 160, 240), 1: (200, 215, 150)}
JOINT: BGR = (30, 30, 30)
PAYLOAD: BGR = (0, 130, 240)
HELD: BGR = (70, 70, 70)
TRAIL: BGR = (200, 200, 200)
GROUND: BGR = (120, 120, 120)
MARK: BGR = (160, 40, 200)


def _darker(c: BGR, k: float = 0.6) -> BGR:
    return (int(c[0] * k), int(c[1] * k), int(c[2] * k))


@dataclass
class Style:
    height: int  # panel height [px]: sets the sizes below

    @property
    def line(self) -> int:
        return max(2, round(self.height / 70))

    @property
    def dot(self) -> int:
        return max(2, round(self.height / 80))

    @property
    def font(self) -> float:
        return max(0.4, self.height / 1000)

    @property
    def text_line(self) -> int:
        return max(14, round(self.height / 22))


def text(cv2: Any, img: Any, words: str, org: Tuple[int, int], st: Style, scale: float = 1.0,
         color: BGR = INK) -> None:
    cv2.putText(img, words, org, cv2.FONT_HERSHEY_SIMPLEX, st.font * scale, color,
                max(1, round(st.font * scale * 1.6)), cv2.LINE_AA)


def draw_ground(cv2: Any, img: Any, stage: Stage, cam: Camera, x0: int, x1: int,
                st: Style) -> None:
    """A view with z up on the screen: the ground line across [x0, x1],
    hatched below; seen from above it: a grid on the floor; from straight
    above: nothing (the ground is the picture)."""
    A = cam.A
    if A[1, 2] < 0.5:
        return
    if A[1, 2] > 0.999:
        v = int(round(cam.oy - cam.s * stage.zg))
        cv2.line(img, (x0, v), (x1, v), GROUND, max(1, st.line // 3), cv2.LINE_AA)
        step = max(8, st.line * 3)
        for u in range(x0 + step // 2, x1, step):
            cv2.line(img, (u, v), (u - step // 2, v + step // 2), GROUND, 1, cv2.LINE_AA)
        return
    F = stage.floor
    for k in np.linspace(0.0, 1.0, 6):
        for p, q in ((F[0] + k * (F[1] - F[0]), F[3] + k * (F[2] - F[3])),
                     (F[0] + k * (F[3] - F[0]), F[1] + k * (F[2] - F[1]))):
            P = cam.px(np.array([p, q]))
            cv2.line(img, tuple(P[0]), tuple(P[1]), TRAIL, 1, cv2.LINE_AA, SHIFT)


def pixels(sc: Scene, cam: Camera, zg: float) -> Dict[str, Any]:
    """Fixed-point pixel coordinates of everything the scene draws, every
    frame, and the depth (toward the viewer) [m] of each thing drawn."""
    foot = sc.origins[:, 0].copy()
    if cam.A[1, 2] > 0.5:
        foot[:, 2] = zg
    v = cam.toward
    O = sc.origins @ v  # (F, L)
    depth = [("body", k, P.mean(axis=1) @ v) for k, P in enumerate(sc.bodies)]
    depth += [("segment", k, (O[:, i] + O[:, j]) / 2)
              for k, (i, j) in enumerate(sc.figure.segments)]
    depth += [("dot", j, O[:, j] + 1e-6) for j in sc.figure.dots]  # over their stick
    depth += [("held", k, P[:, :8].mean(axis=1) @ v) for k, P in enumerate(sc.held)]
    if sc.payload is not None:
        depth.append(("payload", 0, sc.payload.mean(axis=1) @ v))
    return {"origins": cam.px(sc.origins), "foot": cam.px(foot),
            "payload": cam.px(sc.payload) if sc.payload is not None else None,
            "held": [cam.px(P) for P in sc.held], "bodies": [cam.px(P) for P in sc.bodies],
            "trail": cam.px(sc.origins[:, sc.trail]) if sc.trail is not None else None,
            "depth": depth}


def _hull(cv2: Any, img: Any, P: Any, fill: BGR, edge: BGR, width: int) -> None:
    hull = cv2.convexHull(P)
    cv2.fillConvexPoly(img, hull, fill, cv2.LINE_AA, SHIFT)
    cv2.polylines(img, [hull], True, edge, width, cv2.LINE_AA, SHIFT)


def draw_figure(cv2: Any, img: Any, sc: Scene, px: Dict[str, Any], f: int, st: Style,
                cam: Camera) -> None:
    """The figure of frame f (pixel coordinates precomputed by pixels): the
    trail and the base column, then bodies, sticks, held objects and the
    payload from the farthest to the nearest, each joint's dot over its
    stick."""
    fg, O = sc.figure, px["origins"][f]
    if sc.trail is not None and f > 0:
        cv2.polylines(img, [px["trail"][:f + 1]], False, TRAIL, max(1, st.line // 2),
                      cv2.LINE_AA, SHIFT)
    if fg.base:  # a column from the base down to the ground, and a foot
        root, foot = O[0], px["foot"][f]
        cv2.line(img, tuple(root), tuple(foot), GROUND, st.line, cv2.LINE_AA, SHIFT)
        b = st.line * 2 * ONE
        cv2.rectangle(img, tuple(foot - [b, 0]), tuple(foot + [b, b // 2]), GROUND, -1,
                      cv2.LINE_AA, SHIFT)
    order: List[Tuple[float, str, int]] = sorted((float(d[f]), kind, k)
                                                 for kind, k, d in px["depth"])
    edge = max(1, st.line // 2)
    for _, kind, k in order:
        if kind == "body":
            b, P = fg.bodies[k], px["bodies"][k][f]
            side = fg.sides[b.link] if fg.sides else 0
            if b.kind == "sphere":
                r = int(b.radius * cam.s * ONE)
                cv2.circle(img, tuple(P[0]), r, BODY[side], -1, cv2.LINE_AA, SHIFT)
                cv2.circle(img, tuple(P[0]), r, _darker(BODY[side]), edge, cv2.LINE_AA, SHIFT)
            else:
                _hull(cv2, img, P, BODY[side], _darker(BODY[side]), edge)
        elif kind == "segment":
            i, j = fg.segments[k]
            side = fg.sides[j] if fg.sides else 0
            cv2.line(img, tuple(O[i]), tuple(O[j]), LINK[side], st.line, cv2.LINE_AA, SHIFT)
        elif kind == "dot":
            cv2.circle(img, tuple(O[k]), st.dot * ONE, JOINT, -1, cv2.LINE_AA, SHIFT)
        elif kind == "held":
            h, P = fg.held[k], px["held"][k][f]
            _hull(cv2, img, P[:8], HELD, HELD, edge)
            for e in P[8:]:
                cv2.circle(img, tuple(e), int(h.radius * cam.s * ONE), HELD, -1, cv2.LINE_AA,
                           SHIFT)
        else:
            P = px["payload"][f]
            if fg.payload is not None and fg.payload.point:
                cv2.circle(img, tuple(P[0]), 2 * st.dot * ONE, PAYLOAD, -1, cv2.LINE_AA, SHIFT)
            else:
                _hull(cv2, img, P, PAYLOAD, PAYLOAD, edge)


def draw_marks(cv2: Any, img: Any, marks: List[Mark], cam: Camera, t: float, st: Style,
               span: float) -> None:
    """The problem's marks at time t: a target as a ring with a cross (bold
    at its instant), and a thin line along each axis it leaves free; a
    plane as the outline of a square of side 2 span in it (a line where the
    view sees it edge on), bold over its interval."""
    r = max(4, st.dot * 2)
    for m in marks:
        now = m.t0 - 1e-9 <= t <= m.t1 + 1e-9
        width = max(1, st.line // 2) * (2 if now else 1)
        if m.kind == "plane":
            u, v = span * m.free[0], span * m.free[1]
            p = m.points[0]
            corners = cam.px(np.array([p - u - v, p + u - v, p + u + v, p - u + v]))
            cv2.polylines(img, [corners.reshape(-1, 1, 2)], True, MARK, width, cv2.LINE_AA, SHIFT)
            continue
        c = tuple(cam.px(m.points)[0])
        for d in m.free:
            ends = cam.px(np.array([m.points[0] - span * d, m.points[0] + span * d]))
            cv2.line(img, tuple(ends[0]), tuple(ends[1]), MARK, 1, cv2.LINE_AA, SHIFT)
        cv2.circle(img, c, r * ONE, MARK, width, cv2.LINE_AA, SHIFT)
        for dx, dy in ((1, 1), (1, -1)):
            a = (c[0] - dx * r * ONE, c[1] - dy * r * ONE)
            b = (c[0] + dx * r * ONE, c[1] + dy * r * ONE)
            cv2.line(img, a, b, MARK, width, cv2.LINE_AA, SHIFT)
