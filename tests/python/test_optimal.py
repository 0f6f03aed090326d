"""Refined and multi-start solves ([trajectory] control_points = "auto" and
refine, [solver] starts, seed, workers): the levels of a refinement each
start at the coarser optimum's cost and end at or below it (one that left
its basin solved again from the coarser optimum); the starts are
drawn reproducibly within the limits; a seed gives the same motion twice
and on any number of workers; multi-start finds a better optimum than the
straight line on a planar swing where one is known, refined level by
level until converged, within the limits; a start far above the incumbent
is stopped; Result.levels and starts survive the .npz; `poe solve` prints
them and runs its flags."""
from __future__ import annotations

import copy
import math
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import poe
from poe import _cproblem, _multistart, _starts
from test_problem import _toml

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "data" / "problems"
SWING = PROBLEMS / "planar2r_swing.toml"


def swing(file: Path = SWING, **solver: Any) -> Dict[str, Any]:
    """The planar 2R swing-up (joints too weak to hold the arm out: local
    optima in how far it swings back), or another `file`, its URDF path
    absolute."""
    spec = tomllib.loads(file.read_text())
    spec["model"]["urdf"] = str((PROBLEMS / spec["model"]["urdf"]).resolve())
    spec["solver"].update(solver)
    return spec


def swing3(**solver: Any) -> Dict[str, Any]:
    """The planar 3R swing-up refined from 6 control points to 15 (6, 9, 15)."""
    spec = swing(PROBLEMS / "planar3r_swing.toml", **solver)
    spec["trajectory"].update(control_points=6, refine={"tol": 0.005, "max_points": 21})
    return spec


def problem(spec: Dict[str, Any]) -> poe.Problem:
    return poe.Problem.from_dict(spec, PROBLEMS, "swing.toml")


def same_records(a: np.ndarray, b: np.ndarray, *but: str) -> None:
    """Two record arrays equal field by field (NaN equal to NaN), but the
    fields `but`."""
    assert a.dtype == b.dtype and a.shape == b.shape
    for name in a.dtype.names:
        if name not in but:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def cli(*args: Any) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "poe", *map(str, args)], capture_output=True,
                          text=True, timeout=600)


# ---------------------------------------------------------------- refinement

def test_refined_levels_start_where_the_coarser_ended() -> None:
    spec = swing()
    spec["trajectory"].update(control_points=6, refine={"tol": 0.0, "max_points": 21})
    r = problem(spec).solve()
    L = r.levels
    assert list(L["control_points"]) == [6, 9, 15], L
    assert not r.converged and r.control_points.shape == (15, 2)
    for k in range(1, L.size):
        # the same motion on the finer basis: only the effort's quadrature (8
        # Gauss points a span, twice the spans) differs, 3e-7 on 3 spans
        assert abs(L["initial_cost"][k] - L["cost"][k - 1]) <= 1e-5 * L["cost"][k - 1], L
        assert L["cost"][k] <= L["initial_cost"][k] * (1 + 1e-9), L
    assert r.cost == L["cost"][-1] and r.success
    # the refined motion: the ends of the problem, at rest
    np.testing.assert_allclose(r.q[0], spec["start"]["q"], atol=1e-12)
    np.testing.assert_allclose(r.q[-1], spec["goal"]["q"], atol=1e-12)
    np.testing.assert_allclose(r.qd[[0, -1]], 0.0, atol=1e-9)


def test_a_level_that_left_its_basin_is_solved_again_gently() -> None:
    # Ipopt starts the finer level with its bounds pushed far into the
    # interior (bound_push 0.5): from the 3R's optimum at 33 control points
    # that solve ends 0.9 % above the motion it started from, in another
    # optimum; solved again from that motion with the barrier small and the
    # pushes 1e-8 (poe_opt_solve_refined), the level ends below it
    spec = swing(PROBLEMS / "planar3r_swing.toml", ipopt={
        "bound_push": 0.5, "bound_frac": 0.5, "slack_bound_push": 0.5, "slack_bound_frac": 0.5})
    spec["trajectory"].update(control_points=33, refine={"tol": 0.0, "max_points": 63})
    c = problem(spec).c
    x, coarse = c.solve(lambda *_: True)
    assert _multistart.feasible(coarse)
    _, out = c.solve_refined(lambda *_: True, 0.0, 63, solved=(x, coarse))
    fine = out.levels[-1]
    assert [L.control_points for L in out.levels] == [33, 63] and fine.status_code == 0
    assert abs(fine.initial_cost - coarse.cost) <= 1e-7 * coarse.cost
    assert fine.cost <= fine.initial_cost, (fine.initial_cost, fine.cost)


def test_refinement_stops_within_tol() -> None:
    spec = swing()
    spec["trajectory"].update(control_points="auto", refine={"tol": 0.2, "max_points": 40})
    r = problem(spec).solve()
    L = r.levels
    assert L["control_points"][0] == 21  # auto: (40 - 3) / 2 spans, then 39
    change = np.abs(np.diff(L["cost"])) / L["cost"][:-1]
    assert r.converged and change[-1] <= 0.2 and (change[:-1] > 0.2).all(), L


def test_a_level_out_of_iterations_leads_on() -> None:
    spec = swing(PROBLEMS / "weightlifter.toml")
    spec["trajectory"].update(control_points=18, refine={"tol": 0.005, "max_points": 63})
    r = problem(spec).solve(max_iter=60)
    L = r.levels
    # 33 points need more than 60 iterations: that level ends out of them
    # (Maximum_Iterations_Exceeded, -1) within its rows, and 63 starts from it
    assert list(L["control_points"]) == [18, 33, 63] and L["status_code"][1] == -1, L
    assert L["violation"][1] <= 1e-6 and L["initial_cost"][2] <= L["cost"][1] * (1 + 1e-5), L


def test_a_fixed_count_is_one_level() -> None:
    r = problem(swing()).solve()
    assert r.levels.size == 1 and r.levels["control_points"][0] == 12
    assert r.starts.size == 1 and r.starts["kind"][0] == "line" and r.starts["feasible"][0]


def test_refinement_is_refused_where_it_cannot_run() -> None:
    spec = swing()
    spec["trajectory"].update(control_points="auto", degree=5, refine={"max_points": 6})
    with pytest.raises(poe.ProblemError, match=r"\[trajectory\] refine.max_points = 6 "
                                               r"leaves no level of degree 5"):
        problem(spec)
    camel = tomllib.loads((PROBLEMS / "rising_camel.toml").read_text())
    camel["model"]["urdf"] = str((PROBLEMS / camel["model"]["urdf"]).resolve())
    camel["trajectory"]["control_points"] = "auto"
    with pytest.raises(poe.ProblemError, match=r"control_points: a problem with \[\[loop\]\] "
                                               r"is not refined"):
        problem(camel)
    camel["trajectory"]["control_points"] = 40
    camel["solver"]["starts"] = 4
    with pytest.raises(poe.ProblemError, match=r"\[solver\] starts = 4: a problem with "
                                               r"\[\[loop\]\] solves from one start"):
        problem(camel)


# ---------------------------------------------------------------- starts

def test_starts_are_reproducible_within_the_limits() -> None:
    p = problem(swing())
    s = p.settings
    a = _starts.draw(s, p.model, p.spec, 9, seed=3)
    b = _starts.draw(s, p.model, p.spec, 9, seed=3)
    c = _starts.draw(s, p.model, p.spec, 5, seed=3)
    d = _starts.draw(s, p.model, p.spec, 9, seed=4)
    assert [x.kind for x in a] == ["line", "via", "warp", "via2", "via", "warp", "via2", "via",
                                   "warp"]
    assert a[0].control_points is None
    for x, y, z in zip(a[1:], b[1:], c[1:]):  # the first five of nine are the five
        np.testing.assert_array_equal(x.control_points, y.control_points)
        np.testing.assert_array_equal(x.control_points, z.control_points)
    assert any(not np.array_equal(x.control_points, y.control_points)
               for x, y in zip(a[1:], d[1:]))
    for x in a[1:]:
        P = x.control_points
        assert P.shape == (12, 2)
        assert (P >= p.model.lower).all() and (P <= p.model.upper).all()
        np.testing.assert_array_equal(P[:2], [s.q_start, s.q_start])  # at rest at the ends
        np.testing.assert_array_equal(P[-2:], [s.q_end, s.q_end])


def test_hops_are_reproducible_moves_within_the_limits() -> None:
    p = problem(swing())
    s = p.settings
    P = np.linspace(s.q_start, s.q_end, 12)
    a = _starts.hops(s, p.model, p.spec, P, 4, seed=3)
    b = _starts.hops(s, p.model, p.spec, P, 4, seed=3)
    c = _starts.hops(s, p.model, p.spec, P, 4, seed=4)
    assert len(a) == 4
    for x, y, z in zip(a, b, c):
        np.testing.assert_array_equal(x, y)
        assert not np.array_equal(x, z)
        assert (x >= p.model.lower).all() and (x <= p.model.upper).all()
        np.testing.assert_array_equal(x[:2], P[:2])  # the ends kept
        np.testing.assert_array_equal(x[-2:], P[-2:])
        assert 0 < np.abs(x - P).max() <= _starts.HOP + 1e-12


def test_hops_join_the_first_refined_level_on_any_workers() -> None:
    spec = swing(starts=_multistart.HOPS_FROM, workers=1)
    spec["trajectory"]["refine"] = {"tol": 0.005, "max_points": 39}  # 12, 21, 39
    one = problem(spec).solve()
    two = problem(copy.deepcopy(spec)).solve(workers=2)
    st = one.starts
    hops = st[st["kind"] == "hop"]
    assert hops.size == _multistart.hop_count(_multistart.HOPS_FROM), st
    assert list(hops["start"]) == list(range(st.size - hops.size, st.size))
    assert hops["feasible"].any() and (hops["control_points"] >= 21).all()
    assert one.success and one.cost <= min(st["refined_cost"][~np.isnan(st["refined_cost"])])
    assert two.cost == one.cost
    np.testing.assert_array_equal(two.control_points, one.control_points)
    same_records(two.starts, one.starts, "solve_time")


def test_multistart_beats_the_straight_line_and_is_deterministic(tmp_path: Path) -> None:
    spec = swing(starts=6, seed=1, workers=1)
    line = problem(swing()).solve()
    one = problem(spec).solve()
    again = problem(spec).solve()
    two = problem(copy.deepcopy(spec)).solve(workers=2)
    assert one.success and one.cost < line.cost * 0.99, (one.cost, line.cost, one.starts)
    for r in (again, two):
        assert r.cost == one.cost
        np.testing.assert_array_equal(r.control_points, one.control_points)
        same_records(r.starts, one.starts, "solve_time")
    st = one.starts
    assert st.size == 6 and list(st["start"]) == list(range(6))
    assert st["cost"][0] == pytest.approx(line.cost, rel=1e-9)  # start 0 is the line
    assert one.cost == min(st["cost"][st["feasible"]])
    one.save(tmp_path / "r.npz")
    back = poe.Result.load(tmp_path / "r.npz")
    same_records(back.starts, one.starts)
    same_records(back.levels, one.levels)


def test_multistart_refines_the_best_starts() -> None:
    spec = swing(starts=5, workers=1)
    spec["trajectory"]["refine"] = {"tol": 0.005, "max_points": 21}  # from its 12
    r = problem(spec).solve()
    st = r.starts
    refined = st[~np.isnan(st["refined_cost"])]
    assert 1 <= refined.size <= 2 and (refined["control_points"] == 21).all()
    assert r.cost == min(refined["refined_cost"]) and r.control_points.shape == (21, 2)
    assert list(r.levels["control_points"]) == [12, 21]
    assert r.levels["initial_cost"][1] == pytest.approx(r.levels["cost"][0], rel=1e-5)


def test_a_failed_refinement_keeps_the_screened_optimum() -> None:
    def outcome(code: int, cost: float, points: int) -> Any:
        return _cproblem.Outcome("", code, cost, cost, cost, cost, 9, 0.1, 0.0, "",
                                 control_points=points)

    # start 0 refined fine; start 1 screened best, but its refinement ran
    # out of iterations (-1): its 12-point optimum is still the best
    a = _multistart.StartRecord(0, "line", outcome(0, 130.0, 12), outcome(0, 120.0, 21))
    b = _multistart.StartRecord(1, "via", outcome(0, 100.0, 12), outcome(-1, 90.0, 21))
    c = _multistart.StartRecord(2, "warp", outcome(-1, 80.0, 12))
    assert a.kept_refined and a.final is a.refined
    assert not b.kept_refined and b.final is b.screened
    assert not _multistart.feasible(c.final)
    assert _multistart._best([a, b, c], 2) == [b, a]


def test_refined_multistart_beats_the_line_within_limits_on_any_workers() -> None:
    line = problem(swing3()).solve()
    one = problem(swing3(starts=12, seed=0, workers=1)).solve()
    two = problem(swing3(starts=12, seed=0)).solve(workers=2)
    # the 3R swing: a start folds the arm into an optimum 18 % below the line's
    assert one.success and one.cost < 0.9 * line.cost, (one.cost, line.cost, one.starts)
    assert two.cost == one.cost
    np.testing.assert_array_equal(two.control_points, one.control_points)
    same_records(two.starts, one.starts, "solve_time")
    assert list(one.levels["control_points"]) == [6, 9, 15] and one.control_points.shape[0] == 15
    # the best two screened optima refined to 9 points, the better of them to 15
    st = one.starts
    refined = st[~np.isnan(st["refined_cost"])]
    assert sorted(refined["control_points"]) == [9, 15], st
    assert one.cost == min(refined["refined_cost"]) == refined["refined_cost"][
        refined["control_points"] == 15][0]
    # starts far above the best of those 8 before them were stopped, the same on 1 and 2 workers
    stopped = st[st["status"] == "User_Requested_Stop"]
    assert stopped.size and (stopped["start"] >= _multistart.LAG).all(), st
    assert not stopped["feasible"].any()
    for r in (line, one):  # the motion keeps its limits on the 2 kHz grid
        assert max(r.dense_violation.values()) <= 1e-3, r.dense_violation


def test_multistart_refines_until_converged() -> None:
    spec = swing(starts=4, workers=1)
    spec["trajectory"].update(control_points=6, refine={"tol": 0.1, "max_points": 64})
    r = problem(spec).solve()
    L = r.levels
    change = np.abs(np.diff(L["cost"])) / L["cost"][:-1]
    # 6, 9, 15, 27: tol ends it, not max_points (51 would fit)
    assert r.converged and change[-1] <= 0.1 and (change[:-1] > 0.1).all(), L
    assert _cproblem.refine_next(3, L["control_points"][-1]) <= 64


def test_a_start_far_above_the_incumbent_is_stopped() -> None:
    early, margin = _multistart.EARLY, _multistart.MARGIN
    assert _multistart.stopped_early(early, 100 * (1 + margin) + 1, 0.0, 100.0)
    assert not _multistart.stopped_early(early - 1, 1e9, 0.0, 100.0)  # too soon
    assert not _multistart.stopped_early(early, 1e9, 1e-3, 100.0)  # not feasible yet
    assert not _multistart.stopped_early(early, 100 * (1 + margin) - 1, 0.0, 100.0)
    assert not _multistart.stopped_early(early, 1e9, 0.0, math.inf)  # no incumbent


# ---------------------------------------------------------------- poe solve

def test_poe_solve_prints_levels_and_starts(tmp_path: Path) -> None:
    spec = swing()
    spec["trajectory"]["refine"] = {"tol": 0.005, "max_points": 21}  # from its 12
    path = tmp_path / "swing.toml"
    path.write_text(_toml(spec))
    out = cli("solve", path, "-o", tmp_path / "r.npz", "--starts", 4, "--seed", 2,
              "--workers", 2)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "4 starts (seed 2), 4 feasible, screened at 12 control points" in out.stdout
    assert "refinement by knot insertion (tol 0.5 %)" in out.stdout
    assert sum(f"/{4}]: Solve_Succeeded" in line for line in out.stdout.splitlines()) >= 4
    r = poe.Result.load(tmp_path / "r.npz")
    assert r.starts.size == 4 and list(r.levels["control_points"]) == [12, 21]
    bad = cli("solve", path, "-o", tmp_path / "s.npz", "--workers", 2, "--scheduler",
              "tcp://localhost:1")
    assert bad.returncode == 1 and "--workers is for the local pool" in bad.stderr
    bad = cli("solve", path, "-o", tmp_path / "s.npz", "--seed", -1)
    assert bad.returncode != 0 and "expected an integer >= 0" in bad.stderr


def test_poe_solve_on_a_dask_cluster(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed", reason="needs dask[distributed] "
                                                            "(tools/setup.sh installs it)")
    path = tmp_path / "swing.toml"
    path.write_text(_toml(swing()))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster:
        out = cli("solve", path, "-o", tmp_path / "r.npz", "--starts", 3, "--quiet",
                  "--scheduler", cluster.scheduler_address)
    assert out.returncode == 0, out.stdout + out.stderr
    local = problem(swing(starts=3, workers=1)).solve()
    r = poe.Result.load(tmp_path / "r.npz")
    assert r.cost == local.cost  # the same starts, wherever they run
    np.testing.assert_array_equal(r.starts["cost"], local.starts["cost"])

