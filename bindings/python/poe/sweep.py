"""poe sweep: many optimal motions from one problem file.

A sweep file names a base problem (docs/problems.md), fixed changes to it
([set]) and parameter axes ([[axis]]): grids and seeded random samples of
any problem key, addressed by a dotted path such as `trajectory.duration`,
`payload.mass` or `start.q.knee`. Every combination is a case; the cases are
solved in parallel (a local process pool, or a Dask cluster), each warm
started from the solution of its nearest solved neighbour in normalized
parameter space, and written one by one, atomically, into a data set
directory, so that an interrupted sweep resumes where it stopped. A failed
or non-converged case is recorded with its status; the others go on.
docs/sweeps.md has the file format and the data set layout.

>>> spec = {"trajectory": {"duration": 1.5}, "start": {"q": {"knee": -0.25}}}
>>> set_key(spec, "start.q.hip", 1.3, ("ankle", "knee", "hip"))
>>> set_key(spec, "trajectory.duration", 2.0)
>>> spec["start"]["q"], get_key(spec, "trajectory.duration")
({'knee': -0.25, 'hip': 1.3}, 2.0)
"""
from __future__ import annotations

from ._dotted import get_key, set_key
from ._errors import SweepError
from ._store import collect, read_meta, toml_dumps
from ._sweep_file import Axis, Scalar, Sweep, case_spec
from ._sweep_run import SweepSummary, run_sweep

__all__ = ["Axis", "Scalar", "Sweep", "SweepError", "SweepSummary", "run_sweep", "collect",
           "read_meta", "set_key", "get_key", "case_spec", "toml_dumps"]
