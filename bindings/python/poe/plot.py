"""poe.plot: a result's joint angles, speeds and torques over time, and the
solver's cost history (matplotlib, Agg backend), for `poe plot`.

One panel each for q, qd and tau (every joint, one colour each), with the
model's velocity and torque limits as dotted lines in the joint's colour
(like Figure 7 of Bobrow et al. 2001), and a last panel with the cost and
the constraint violation of every iteration when the result holds a
history. The model (for the limits) is the URDF of the result's problem
file, or `model`; without either the limits are left out.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, List, Optional, Union

import numpy as np

from ._figure import model_of
from ._model import Model
from ._motion import Motion, load_motion
from .render import check_output

__all__ = ["plot_result"]

PathLike = Union[str, "os.PathLike[str]"]


def _pyplot() -> Any:
    try:  # matplotlib is optional: imported where a plot is drawn
        import matplotlib
    except ImportError as e:
        raise RuntimeError(f"plotting needs matplotlib ({e}): pip install matplotlib "
                           "(tools/setup.sh installs it)") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _limits(motion: Motion, model: Optional[PathLike]) -> Optional[Any]:
    """The Model whose limits to draw, or None when none is found."""
    if model is None and motion.problem_file() is None:
        return None
    urdf, _ = model_of(motion, model)
    m = Model.from_urdf(urdf)
    if m.joint_names != motion.joint_names:
        raise ValueError(f"{motion.source}: the motion's joints ({', '.join(motion.joint_names)}) "
                         f"are not those of {urdf} ({', '.join(m.joint_names)})")
    return m


def plot_result(path: PathLike, out: PathLike, model: Optional[PathLike] = None,
                dpi: int = 110) -> List[str]:
    """Writes the plots of the result file `path` to the picture `out`
    (.png, .pdf or .svg); returns the panels' titles."""
    src = os.fspath(path)
    dst = os.fspath(out)
    check_output(dst, (".png", ".pdf", ".svg"), "plot")
    motion = load_motion(src)
    with np.load(src, allow_pickle=False) as z:
        qd = z["qd"] if "qd" in z.files else None
        history = z["history"] if "history" in z.files else None
    if qd is not None and qd.shape != motion.q.shape:
        raise ValueError(f"{src}: qd {qd.shape} is not shaped as q {motion.q.shape}")
    if qd is None:  # an older or hand-made result: differentiate q
        qd = np.gradient(motion.q, motion.t, axis=0)
    limits = _limits(motion, model)
    plt = _pyplot()
    t, names = motion.t, motion.joint_names
    prismatic = limits is not None and "prismatic" in limits.joint_types
    unit = (lambda r, p: f"[{r} or {p}]" if prismatic else f"[{r}]")  # noqa: E731
    panels = [("joint angles", "q " + unit("rad", "m"), motion.q, None),
              ("joint speeds", "qd " + unit("rad/s", "m/s"), qd,
               limits.velocity_limit if limits is not None else None)]
    if motion.tau is not None:
        panels.append(("joint torques", "tau " + unit("N m", "N"), motion.tau,
                       limits.effort_limit if limits is not None else None))
    has_history = history is not None and history.ndim == 2 and history.shape[0] > 0 \
        and history.shape[1] >= 2
    rows = len(panels) + int(has_history)
    fig, axes = plt.subplots(rows, 1, figsize=(8.0, 2.6 * rows), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    title = Path(motion.problem).stem if motion.problem else Path(src).stem
    titles = []
    for ax, (name, ylabel, y, lim) in zip(axes[:, 0], panels):
        for j, joint in enumerate(names):
            c = colours[j % len(colours)]
            ax.plot(t, y[:, j], color=c, label=joint, linewidth=1.5)
            if lim is not None and np.isfinite(lim[j]):
                for sign in (-1, 1):
                    ax.axhline(sign * lim[j], color=c, linestyle=":", linewidth=1.2)
        ax.set_ylabel(ylabel)
        ax.set_xlim(t[0], t[-1])
        ax.grid(True, alpha=0.3)
        ax.set_title(f"{title}: {name}" + (" (dotted: limits)" if lim is not None else ""),
                     fontsize=10)
        titles.append(name)
    axes[0, 0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[len(panels) - 1, 0].set_xlabel("t [s]")
    if has_history:
        assert history is not None
        ax = axes[-1, 0]
        ax.plot(history[:, 0], history[:, 1], color="k", linewidth=1.5, label="cost")
        if np.all(history[:, 1] > 0):
            ax.set_yscale("log")
        ax.set_xlabel("iteration")
        ax.set_ylabel("cost")
        ax.grid(True, alpha=0.3)
        positive = history[:, 2] > 0 if history.shape[1] >= 3 else np.zeros(0, bool)
        if np.any(positive):  # violations of 0 have no place on a log scale
            ax2 = ax.twinx()
            ax2.semilogy(history[positive, 0], history[positive, 2], color="tab:red",
                         linewidth=1.0, linestyle="--", label="violation")
            ax2.set_ylabel("constraint violation", color="tab:red")
        ax.set_title(f"{title}: cost history of the solve", fontsize=10)
        titles.append("cost history")
    fig.tight_layout()
    try:
        fig.savefig(dst, dpi=dpi)
    finally:
        plt.close(fig)
    return titles
