"""poe: robot kinematics and dynamics in the product-of-exponentials form.

The Python front end of the poe C core (libpoe): load a fixed-base robot
from URDF, run inverse dynamics (recursive Newton-Euler), its exact
derivatives, the mass matrix, forward dynamics, poses and Jacobians on it,
one state or many at once, and export the model as C source for firmware.

>>> import numpy as np, poe
>>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
>>> q = np.array([0.3, -0.5]); qd = np.array([1.0, 0.0]); qdd = np.zeros(2)
>>> tau = arm.inverse_dynamics(q, qd, qdd)            # [N m]
>>> bool(np.allclose(arm.forward_dynamics(q, qd, tau), qdd))
True

Units are SI throughout (m, rad, kg, s, N, N m); twists are (w, v) and
wrenches (n, f), angular part first. Bad models raise poe.ModelError (a
ValueError); bad arguments raise ValueError.
"""
from . import _coupled, dataset, examples, primitives, sweep
from ._errors import ModelError, ModelWarning, ProblemError, ProblemWarning, status_string
from ._loops import Loop
from ._model import Model
from ._playback import Playback
from ._problem import Problem
from ._result import Result
from ._settings import Cartesian
from ._spline import BSpline, effort
from ._version import __version__

__all__ = ["BSpline", "Cartesian", "Loop", "Model", "ModelError", "ModelWarning", "Playback", "Problem",
           "ProblemError", "ProblemWarning", "Result", "effort", "examples", "status_string",
           "dataset", "primitives", "sweep", "__version__"]
