"""Arguments of the Model's methods as the C loops take them: float64,
C-contiguous, (n,) for one state or (N, n) for N."""
from __future__ import annotations

from typing import Any, Callable, List, Mapping, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._geometry import transform_matrix

__all__ = ["as_states", "link_wrenches", "real_array"]

F64 = np.dtype(np.float64)
Array = NDArray[np.float64]


def real_array(x: Any, name: str) -> Array:
    """x as a float64 C-contiguous array: any real dtype and memory layout,
    converted (one copy at most); booleans, complex numbers and text are
    refused."""
    a = np.asarray(x) if isinstance(x, np.ndarray) else None
    if a is None:
        try:
            a = np.asarray(x, dtype=F64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}: cannot be read as an array of floats ({e})") from None
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
        raise ValueError(f"{name}: dtype {a.dtype}, expected real numbers")
    return np.asarray(a, dtype=F64, order="C")


def as_states(n: int, *named: Tuple[str, Any]) -> Tuple[List[Array], int]:
    """The (name, value) pairs as states of n joints: float64 C-contiguous
    arrays (real_array), each (n,) or (N, n); a single state (n,) is broadcast
    against the others' N. Returns the arrays, all of one shape, and N (1
    when all are single states). ValueError names the argument and the
    shape expected."""
    arrays = [real_array(x, name) for name, x in named]
    rows: Optional[int] = None  # N of the batches so far
    for (name, _), a in zip(named, arrays):
        if not (a.shape == (n,) or (a.ndim == 2 and a.shape[1] == n)):
            raise ValueError(f"{name}: shape {a.shape}, expected ({n},) or (N, {n}) for this "
                             f"{n}-joint model")
        if a.ndim == 2:
            if rows is not None and a.shape[0] != rows:
                raise ValueError(f"{name}: {a.shape[0]} states, the arguments before it have "
                                 f"{rows}")
            rows = a.shape[0]
    if rows is None:
        return arrays, 1
    return [a if a.ndim == 2 else np.ascontiguousarray(np.broadcast_to(a, (rows, n)))
            for a in arrays], rows


def link_wrenches(fext: Mapping[str, ArrayLike], frame: Callable[[str], Tuple[int, Any]],
                  rows: int, n: int, batch: bool) -> Array:
    """The wrenches (N, n, 6) on the C model's links of `fext`, URDF link
    name -> wrench (n, f) in that link's frame, (6,) or (N, 6): each moved
    to the frame of the C link that carries it, (n', f') = (R n + p x R f,
    R f) with (R, p) the link's pose there (`frame(name)`: the C link, -1
    for the base, where a wrench moves nothing, and the pose)."""
    if not isinstance(fext, Mapping):
        raise ValueError(f"fext: {type(fext).__name__}, expected a dict of link name -> "
                         "wrench (n, f)")
    F = np.zeros((rows, n, 6))
    for name, wrench in fext.items():
        link, T = frame(name)
        w = real_array(wrench, f"fext[{name!r}]")
        if w.shape != (6,) and w.shape != (rows, 6):
            raise ValueError(f"fext[{name!r}]: shape {w.shape}, expected (6,)"
                             + (f" or ({rows}, 6)" if batch else ""))
        if not np.isfinite(w).all():
            raise ValueError(f"fext[{name!r}]: not finite: {w}")
        if link >= 0:
            H = transform_matrix(T)
            f = w[..., 3:] @ H[:3, :3].T
            F[:, link, :3] += w[..., :3] @ H[:3, :3].T + np.cross(H[:3, 3], f)
            F[:, link, 3:] += f
    return F
