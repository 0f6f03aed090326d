"""poe's optimal motions against CasADi + Ipopt at a known optimum:
tools/compare_casadi.py at a reduced size (a few seconds).

A planar 2R arm swings rest to rest in fixed time with the least effort. For
each number m of cubic B-spline control points, poe's optimum must equal the
optimum CasADi finds on the same spline space (its own B-spline basis,
quadrature and closed-form dynamics; exact Hessian) to 1e-6 relative, and be
no worse; and as m grows, poe's optimum must decrease toward the optimum of
Hermite-Simpson direct collocation on a fine grid (the infinite-dimensional
problem), staying above it. Skipped if casadi is not installed."""
from __future__ import annotations

from typing import Any, Dict

import numpy as np
import pytest

try:
    import casadi  # noqa: F401
except ImportError as e:
    pytest.skip(f"casadi is not importable ({e}; pip install casadi, as tools/setup.sh "
                "does): no CasADi comparison", allow_module_level=True)

import poe  # noqa: E402
from tools import compare_casadi as cc  # noqa: E402

pytestmark = pytest.mark.skipif(not poe._cproblem.HAVE_OPTIMIZER,
                                reason="poe was built without Ipopt (no poe.Problem.solve)")


@pytest.fixture(scope="module")
def out() -> Dict[str, Any]:
    return cc.known_optimum(**cc.QUICK)


def test_dynamics_agree(out: Dict[str, Any]) -> None:
    """The closed-form 2R equations, this file's URDF RNEA and poe's RNEA."""
    assert out["check_rnea"] < 1e-12, out["check_rnea"]
    assert out["check_poe"] < 1e-12, out["check_poe"]


def test_collocation_converges(out: Dict[str, Any]) -> None:
    """The fine-grid reference is converged: both grids solved, and the two
    values agree to 1e-5 relative (the O(h^4) error)."""
    Js = [c["J"] for c in out["colloc"]]
    assert all(c["success"] for c in out["colloc"]), [c["status"] for c in out["colloc"]]
    assert abs(Js[-1] / Js[-2] - 1) < 1e-5, Js


def test_poe_equals_casadi_on_the_spline_space(out: Dict[str, Any]) -> None:
    """Same m: the same optimum (1e-6 relative), poe no worse, the same
    control points (1e-5 rad)."""
    for r in out["rows"]:
        assert r["poe_ok"] and r["spline_ok"], (r["m"], r["poe_status"])
        assert abs(r["poe"] / r["spline"] - 1) <= cc.REL_EQUAL, r
        assert r["poe"] <= r["spline"] * (1 + cc.REL_EQUAL), r
        assert r["dP"] < 1e-5, (r["m"], r["dP"])


def test_poe_decreases_toward_the_true_optimum(out: Dict[str, Any]) -> None:
    """Larger m: lower J, never below J* (up to the collocation error), and
    closer to the collocation trajectory; at m = 11 within 1% of J*."""
    Js = out["J_star"]
    slack = max(10 * out["J_star_err"], 1e-9 * Js)
    rows = out["rows"]
    for a, b in zip(rows, rows[1:]):
        assert b["poe"] < a["poe"], (a["m"], a["poe"], b["m"], b["poe"])
        assert b["dq"] < a["dq"], (a["m"], a["dq"], b["m"], b["dq"])
    assert all(r["poe"] >= Js - slack for r in rows), (Js, [r["poe"] for r in rows])
    assert rows[-1]["poe"] / Js - 1 < 0.01, (rows[-1]["poe"], Js)


def test_quadrature_is_accurate(out: Dict[str, Any]) -> None:
    """poe's J (8 Gauss points per knot span) is the spline's J to 1e-6."""
    for r in out["rows"]:
        assert abs(r["poe_fine"] / r["poe"] - 1) < 1e-6, r


def test_all_claims(out: Dict[str, Any]) -> None:
    assert cc.check(out) == []
    assert "| m | poe J |" in cc.table(out)
    assert np.isfinite(out["J_star"])
