"""poe sweep, the data set and motion primitives: dotted problem
keys, sweep-file errors, grids and seeded samples, a local pool and a real
Dask LocalCluster, failures recorded, resume after a partial run and after
a kill, primitives fitted, blended into a problem file and measured on
held-out cases. The robot is the 2R arm of test_problem (a solve takes
about 0.04 s)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import poe
from poe.sweep import Sweep, SweepError, get_key, run_sweep, set_key
from test_problem import TWO_LINK

pa = pytest.importorskip("pyarrow", reason="the data set table needs pyarrow "
                                           "(tools/setup.sh installs it)")

ROOT = Path(__file__).resolve().parents[2]
JOINTS = ("j1", "j2")
PROBLEM = """[model]
urdf = "two.urdf"
[trajectory]
degree = 3
control_points = 7
duration = 1.2
[start]
q = [0.0, 0.0]
[goal]
q = { j1 = -1.0, j2 = 1.2 }
[limits]
velocity = true
torque = true
check_points = 30
[solver]
tol = 1e-8
"""


@pytest.fixture()
def base(tmp_path: Path) -> Path:
    (tmp_path / "two.urdf").write_text(TWO_LINK)
    (tmp_path / "arm.toml").write_text(PROBLEM)
    return tmp_path


def sweep_file(base: Path, body: str, name: str = "s.toml") -> Path:
    path = base / name
    path.write_text('[sweep]\nproblem = "arm.toml"\n' + body)
    return path


GRID = """[set]
payload = { link = "tip" }
[[axis]]
key = "payload.mass"
linspace = [0.0, 2.0, 3]
[[axis]]
key = "trajectory.duration"
values = [1.0, 1.2, 1.4]
"""


def rows(out: Path) -> Dict[int, Dict[str, Any]]:
    return {int(p.stem): json.loads(p.read_text()) for p in (out / "cases").glob("*.json")}


def cli(*args: str, **kw: Any) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "poe", *args], capture_output=True, text=True,
                          **kw)


# ---------------------------------------------------------------- keys and files

def test_dotted_keys_set_and_get() -> None:
    spec: Dict[str, Any] = {"start": {"q": [0.1, 0.2]}, "goal": {"q": {"j2": 1.0}},
                            "cost": {"weights": 2.0},
                            "cartesian": {"link": "tip", "position": [1.0, 0.0, 0.5]}}
    set_key(spec, "trajectory.duration", 2.0)                 # a new table
    set_key(spec, "start.q.j2", 0.5, JOINTS)                  # a list, by joint name
    set_key(spec, "goal.q.j1", -1.0, JOINTS)                  # a table
    set_key(spec, "cost.weights.1", 3.0, JOINTS)              # one number -> a list
    set_key(spec, "cost.terminal_target.j1", 0.3, JOINTS)     # missing: starts from the goal
    set_key(spec, "drives.viscous.j1", 0.1, JOINTS)           # missing: a table (default 0)
    set_key(spec, "solver.ipopt.mu_strategy", "adaptive")     # a new Ipopt option
    set_key(spec, "cartesian.0.position.2", 0.7)              # [[cartesian]] element
    assert spec["trajectory"] == {"duration": 2.0}
    assert spec["start"]["q"] == [0.1, 0.5] and spec["goal"]["q"] == {"j2": 1.0, "j1": -1.0}
    assert spec["cost"]["weights"] == [2.0, 3.0]
    assert spec["cost"]["terminal_target"] == [0.3, 1.0]
    assert spec["drives"] == {"viscous": {"j1": 0.1}}
    assert spec["solver"]["ipopt"] == {"mu_strategy": "adaptive"}
    assert spec["cartesian"][0]["position"] == [1.0, 0.0, 0.7]
    assert get_key(spec, "start.q.j2", JOINTS) == 0.5
    assert get_key(spec, "goal.q.1", JOINTS) == 1.0
    assert get_key(spec, "payload.mass", JOINTS, 0.0) == 0.0
    for key, message in [("traj.duration", "unknown table [traj]"),
                         ("trajectory.durat", "unknown key 'durat' in [trajectory]"),
                         ("start.q.j3", "no joint named 'j3'"),
                         ("cartesian.5.position", "not an index below 1"),
                         ("cartesian.position", "numbered from 0"),
                         ("trajectory.duration.0", "no list or table there"),
                         ("duration", "TABLE.KEY")]:
        with pytest.raises(SweepError, match=message.replace("[", r"\[")):
            set_key(dict(spec), key, 1.0, JOINTS)


BAD = [
    ("[junk]\n", "unknown table [junk]"),
    ("[sweep]\nseeds = 1\n", "unknown key 'seeds'"),
    ('[[axis]]\nkey = "trajectory.duration"\nvalues = []\n', "values must be a non-empty list"),
    ('[[axis]]\nkey = "trajectory.duration"\nlinspace = [1, 2]\n', "linspace = [first, last, "),
    ('[[axis]]\nkey = "trajectory.duration"\nlinspace = [1, 2, 0]\n', "expected an integer >= 1"),
    ('[[axis]]\nkey = "trajectory.duration"\nvalues = [1]\nuniform = [1, 2]\n', "exactly one"),
    ('[[axis]]\nkey = "trajectory.dur"\nvalues = [1]\n', "unknown key 'dur'"),
    ('[[axis]]\nkey = "trajectory.duration"\nvalues = ["long"]\n', '"long" is not a number'),
    ('[[axis]]\nkey = "start.q"\nvalues = [[0, 1]]\n', "address an element, e.g. start.q.j1"),
    ('[[axis]]\nkey = "start.q.elbow"\nvalues = [0.1]\n', "no joint named 'elbow'"),
    ('[[axis]]\nkey = "trajectory.control_points"\nuniform = [6, 9]\n', "use choice"),
    ('[[axis]]\nkey = "trajectory.control_points"\nvalues = [7.5]\n', "7.5 is not an integer"),
    ('[[axis]]\nkey = "trajectory.free_start"\nvalues = [1]\n', "1 is not a boolean"),
    ('[[axis]]\nkey = "trajectory.duration"\nuniform = [1, 2]\n', "need [sweep] samples >= 1"),
    ('[[axis]]\nkey = "trajectory.duration"\nvalues = [1]\n[[axis]]\nkey = '
     '"trajectory.duration"\nvalues = [2]\n', "appears twice"),
    ('[[axis]]\nvalues = [1]\n', "key (a dotted problem key"),
    ('[set]\n"trajectory.degree" = 4\n', "trajectory.degree: 4 is not 3 or 5"),
    ('[set]\n"trajectory.degree" = "cubic"\n', '"cubic" is not an integer (3 or 5)'),
]


@pytest.mark.parametrize("body,message", BAD, ids=[m for _, m in BAD])
def test_bad_sweep_file(base: Path, body: str, message: str) -> None:
    path = base / "bad.toml"
    head = '[sweep]\nproblem = "arm.toml"\n'
    path.write_text(body.replace("[sweep]\n", head) if body.startswith("[sweep]") else head + body)
    with pytest.raises(SweepError) as e:
        Sweep.from_toml(path)
    assert message in str(e.value), str(e.value)
    assert str(path) in str(e.value)


def test_missing_problem_and_samples_without_random_axes(base: Path) -> None:
    (base / "a.toml").write_text("[sweep]\n")
    with pytest.raises(SweepError, match="problem .* is required"):
        Sweep.from_toml(base / "a.toml")
    (base / "b.toml").write_text('[sweep]\nproblem = "nothing.toml"\n')
    with pytest.raises(SweepError, match="cannot read"):
        Sweep.from_toml(base / "b.toml")
    with pytest.raises(SweepError, match="no axis is random"):
        Sweep.from_toml(sweep_file(base, 'samples = 3\n[[axis]]\nkey = "trajectory.duration"\n'
                                         'values = [1.0]\n'))


def test_grids_times_seeded_samples(base: Path) -> None:
    body = ('samples = 4\nseed = 7\n[[axis]]\nkey = "trajectory.duration"\nvalues = [1.0, 1.5]\n'
            '[[axis]]\nkey = "goal.q.j1"\nuniform = [-1.2, -0.8]\n'
            '[[axis]]\nkey = "trajectory.degree"\nchoice = [3, 5]\n')
    s = Sweep.from_toml(sweep_file(base, body))
    again = Sweep.from_toml(sweep_file(base, body, "again.toml"))
    assert len(s.cases) == 8 and s.cases == again.cases            # seeded
    assert [c["trajectory.duration"] for c in s.cases] == [1.0] * 4 + [1.5] * 4
    g = np.array([c["goal.q.j1"] for c in s.cases])
    assert np.all((g >= -1.2) & (g <= -0.8)) and np.unique(g).size == 8
    assert {c["trajectory.degree"] for c in s.cases} <= {3, 5}
    spec = s.case(0)
    assert spec["goal"]["q"]["j1"] == s.cases[0]["goal.q.j1"] and spec["goal"]["q"]["j2"] == 1.2
    X = s.features()
    assert X.shape == (8, 3) and X[:, 0].tolist() == [0.0] * 4 + [1.0] * 4
    assert len(set(s.groups())) == len({c["trajectory.degree"] for c in s.cases})


# ---------------------------------------------------------------- running

def test_local_pool_warm_starts_and_the_data_set(base: Path) -> None:
    s = Sweep.from_toml(sweep_file(base, GRID))
    warm = run_sweep(s, base / "warm", workers=2)
    cold = run_sweep(s, base / "cold", workers=2, warm_start=False)
    assert warm.complete and warm.converged == 9 and cold.converged == 9
    ds, dc = poe.dataset.load(base / "warm"), poe.dataset.load(base / "cold")
    assert len(ds) == 9 and ds.params == ("payload.mass", "trajectory.duration")
    np.testing.assert_array_equal(ds["case"], np.arange(9))
    np.testing.assert_allclose(ds["payload.mass"], np.repeat([0.0, 1.0, 2.0], 3))
    np.testing.assert_allclose(ds["payload"], ds["payload.mass"])       # the key was set
    np.testing.assert_allclose(ds["duration"], ds["trajectory.duration"])
    # the same optima, fewer iterations from the neighbours
    np.testing.assert_allclose(ds["cost"], dc["cost"], rtol=1e-6)
    assert ds["iterations"].sum() < dc["iterations"].sum()
    kinds = list(ds["warm_start"])
    assert set(dc["warm_start"]) == {"none"} and kinds.count("neighbour") >= 7
    for i in np.flatnonzero(ds["warm_start"] == "neighbour"):
        j = ds["warm_case"][i]
        assert ds.success[j] and 0 < ds["warm_distance"][i] <= 0.5 + 1e-12
    assert ds.control_points.shape == (9, 7, 2)
    r = ds.result(4)
    assert r.success and r.payload == 1.0 and r.duration == 1.2 and r.q.shape[1] == 2
    assert Path(r.problem) == (base / "warm" / "problem.toml").resolve()
    assert poe.Problem.from_toml(r.problem).model.joint_names == JOINTS
    assert len({w.split(":")[1] for w in ds["worker"]}) == 2    # both workers
    np.testing.assert_allclose(ds.problem(4).solve().cost, r.cost, rtol=1e-9)


def test_failures_are_recorded_and_the_rest_goes_on(base: Path) -> None:
    body = ('[[axis]]\nkey = "start.q.j1"\nvalues = [0.0, 3.0]\n'      # 3 rad: outside limits
            '[[axis]]\nkey = "solver.max_iter"\nvalues = [100, 3]\n')   # 3: not converged
    out = base / "ds"
    s = run_sweep(sweep_file(base, body), out, workers=2)
    assert s.complete and s.solved == 4 and s.converged == 1 and s.failed == 3
    ds = poe.dataset.load(out)
    status = dict(zip(ds["case"], ds["status"]))
    assert status[0] == "Solve_Succeeded" and status[1] == "Maximum_Iterations_Exceeded"
    assert status[2] == status[3] == "error"
    err = dict(zip(ds["case"], ds["error"]))
    assert "[start] q.j1 = 3.0 is above the joint's upper limit 2.0" in err[2]
    assert np.isnan(ds.control_points[2]).all() and ds["trajectory"][2] is None
    assert ds.result(1).iterations == 3                        # written anyway
    done = cli("sweep", str(base / "s.toml"), "-o", str(out))  # nothing to do, status 3
    assert done.returncode == 3 and "0 cases" in done.stdout and "4 were done" in done.stdout


def test_a_lost_worker_costs_one_case(base: Path) -> None:
    env = dict(os.environ, POE_SWEEP_CRASH_CASES="4")
    out = cli("sweep", str(sweep_file(base, GRID)), "-o", str(base / "ds"), "--workers", "2",
              "--quiet", env=env)
    assert out.returncode == 3, out.stderr
    ds = poe.dataset.load(base / "ds")
    assert len(ds) == 9 and ds.success.sum() == 8
    lost = np.flatnonzero(~ds.success)
    assert ds["case"][lost].tolist() == [4] and ds["status"][lost[0]] == "worker_lost"


def test_resume_a_partial_data_set(base: Path) -> None:
    path, out = sweep_file(base, GRID), base / "ds"
    run_sweep(path, out, workers=1)
    for case in (2, 7):  # as if interrupted before these were written
        (out / "cases" / f"{case:06d}.json").unlink()
        (out / "cases" / f"{case:06d}.npz").unlink()
    (out / "cases" / ".000003.json.123.tmp").write_text("{half a row")
    before = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    s = run_sweep(path, out, workers=1)
    assert (s.skipped, s.solved, s.converged) == (7, 2, 2)
    after = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    assert ".000003.json.123.tmp" not in after
    assert all(after[k] == v for k, v in before.items() if not k.startswith("."))
    ds = poe.dataset.load(out)
    assert len(ds) == 9 and ds.success.all()
    assert {int(c) for c in ds["case"][ds["warm_start"] == "neighbour"]} >= {2, 7}
    (base / "other.toml").write_text(path.read_text().replace("[1.0, 1.2, 1.4]", "[1.0, 1.3]"))
    with pytest.raises(SweepError, match="holds another sweep"):
        run_sweep(base / "other.toml", out)


def _wait_rows(out: Path, count: int, proc: subprocess.Popen, timeout: float = 60) -> None:
    t0 = time.monotonic()
    while len(list((out / "cases").glob("*.json"))) < count:
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        assert time.monotonic() - t0 < timeout, "no progress"
        time.sleep(0.02)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_an_interrupted_sweep_resumes(base: Path, sig: int) -> None:
    body = ('[[axis]]\nkey = "goal.q.j1"\nlinspace = [-1.2, -0.6, 6]\n'
            '[[axis]]\nkey = "trajectory.duration"\nlinspace = [1.0, 1.5, 5]\n')
    path, out = sweep_file(base, body), base / "ds"
    cmd = [sys.executable, "-m", "poe", "sweep", str(path), "-o", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_rows(out, 3, proc)
        proc.send_signal(sig)
        stdout, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    first = rows(out)
    assert 3 <= len(first) < 30
    if sig == signal.SIGTERM:
        assert proc.returncode == 130 and "run the same command again" in stdout
    workers = {int(r["worker"].split(":")[1]) for r in first.values()}
    time.sleep(0.2)
    for pid in workers:  # the pool went with its parent, even under SIGKILL
        assert not Path(f"/proc/{pid}").exists() or "zombie" in Path(
            f"/proc/{pid}/status").read_text().lower(), f"worker {pid} outlived the sweep"
    stamps = {i: (out / "cases" / f"{i:06d}.json").stat().st_mtime_ns for i in first}
    done = subprocess.run(cmd + ["--quiet"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{len(first)} were done before" in done.stdout
    assert len(rows(out)) == 30
    assert all((out / "cases" / f"{i:06d}.json").stat().st_mtime_ns == t
               for i, t in stamps.items())
    assert len(poe.dataset.load(out)) == 30


def test_dask_local_cluster(base: Path) -> None:
    distributed = pytest.importorskip("distributed", reason="needs dask[distributed] "
                                                            "(tools/setup.sh installs it)")
    path = sweep_file(base, GRID)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster:
        out = cli("sweep", str(path), "-o", str(base / "ds"), "--scheduler",
                  cluster.scheduler_address, timeout=180)
        assert out.returncode == 0, out.stdout + out.stderr
        assert "on the Dask scheduler tcp://" in out.stdout
        with distributed.Client(cluster) as client:
            pids = set(client.run(os.getpid).values())
    ds = poe.dataset.load(base / "ds")
    assert len(ds) == 9 and ds.success.all() and list(ds["warm_start"]).count("neighbour") >= 7
    ran = {int(w.split(":")[1]) for w in ds["worker"]}
    assert ran <= pids and len(ran) == 2, (ran, pids)     # the cluster's two worker processes
    np.testing.assert_allclose(ds["cost"][5], ds.problem(5).solve().cost, rtol=1e-6)


# ---------------------------------------------------------------- primitives

PRIM = ('[[axis]]\nkey = "goal.q.j1"\nlinspace = [-1.3, -0.7, 5]\n'
        '[[axis]]\nkey = "goal.q.j2"\nlinspace = [0.8, 1.4, 4]\n'
        '[[axis]]\nkey = "trajectory.duration"\nvalues = [1.0, 1.4]\n')


@pytest.fixture(scope="module")
def prim_data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A sweep over the goal and the duration (40 cases), solved once."""
    here = tmp_path_factory.mktemp("prim")
    (here / "two.urdf").write_text(TWO_LINK)
    (here / "arm.toml").write_text(PROBLEM)
    run_sweep(sweep_file(here, PRIM), here / "ds", workers=2)
    return here / "ds"


def test_primitives_fit_blend_and_problem_files(prim_data: Path, base: Path) -> None:
    prim, train, held = poe.primitives.fit(prim_data, 3, holdout=0.25, seed=1)
    assert len(train) == 30 and len(held) == 10 and not set(train) & set(held)
    assert prim.components.shape == (3, 7, 2) and prim.poly == 2
    flat = prim.components.reshape(3, -1)
    np.testing.assert_allclose(flat @ flat.T, np.eye(3), atol=1e-12)  # orthonormal
    assert np.all(np.diff(prim.explained) <= 0) and 0 < prim.explained.sum() <= 1
    ds = poe.dataset.load(prim_data)
    i = train[0]
    P = prim.blend(ds.array("q_start")[i], ds.array("q_end")[i], prim.weights[0])
    resid = np.abs(P - ds.control_points[i]).max()
    assert resid < 0.1 * np.abs(ds.control_points[i]).max()      # three components suffice
    np.testing.assert_allclose(P[:2], np.repeat(ds.array("q_start")[i][None], 2, 0), atol=1e-12)
    np.testing.assert_allclose(P[-2:], np.repeat(ds.array("q_end")[i][None], 2, 0), atol=1e-12)
    prim.save(base / "p.npz")
    back = poe.primitives.Primitives.load(base / "p.npz")
    np.testing.assert_array_equal(back.predict([-1.0, 1.0, 1.2]), prim.predict([-1.0, 1.0, 1.2]))

    text = (base / "arm.toml").read_text()
    (base / "blend.toml").write_text(text + '[initial]\nprimitives = "p.npz"\n')
    pb = poe.Problem.from_toml(base / "blend.toml")             # weights fitted on its goal
    P0 = pb.initial_control_points
    assert P0 is not None and P0.shape == (7, 2)
    np.testing.assert_allclose(P0[-1], [-1.0, 1.2])
    r = pb.solve()
    assert r.success
    (base / "w.toml").write_text(text + '[initial]\nprimitives = "p.npz"\nweights = [0, 0, 0]\n')
    np.testing.assert_allclose(poe.Problem.from_toml(base / "w.toml").initial_control_points,
                               prim.blend([0, 0], [-1.0, 1.2], np.zeros(3)))
    for extra, message in [('weights = [1.0]\n', "weights must be a list of 3 numbers"),
                           ('control_points = [[0, 0]]\n', "control_points or primitives"),
                           ('weights = [1, 2, 3]\nprimitives = "missing.npz"\n',
                            "not a primitives file")]:
        body = extra if "missing" in extra else 'primitives = "p.npz"\n' + extra
        (base / "bad.toml").write_text(text + "[initial]\n" + body)
        with pytest.raises(poe.ProblemError, match=message):
            poe.Problem.from_toml(base / "bad.toml")
    (base / "bad.toml").write_text(text.replace("control_points = 7", "control_points = 8") +
                                   '[initial]\nprimitives = "p.npz"\n')
    with pytest.raises(poe.ProblemError, match="7 control points of degree 3; the problem 8"):
        poe.Problem.from_toml(base / "bad.toml")


def test_cli_primitives_saves_iterations_on_held_out_cases(prim_data: Path) -> None:
    out = cli("primitives", str(prim_data), "-k", "3", "--evaluate", "6", "--seed", "1")
    assert out.returncode == 0, out.stderr
    assert "component 1:" in out.stdout and "fewer" in out.stdout
    report = json.loads((prim_data / "primitives.json").read_text())
    ev = report["evaluation"]
    assert report["k"] == 3 and ev["count"] == 6
    assert ev["primitives"]["converged"] == 6 and ev["neighbour"]["converged"] == 6
    assert ev["primitives"]["mean_iterations"] < ev["cold"]["mean_iterations"]
    assert (prim_data / "primitives.npz").exists()


@pytest.mark.parametrize("module", ["poe.sweep", "poe._blend", "poe._schema", "poe._dotted", "poe._warm"])
def test_docstring_examples(module: str) -> None:
    import doctest
    import importlib
    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0 and result.attempted > 0, f"doctest failures in {module}"


def test_the_shipped_sweeps_load() -> None:
    s = Sweep.from_toml(ROOT / "data" / "sweeps" / "weightlifter_payload.toml")
    assert len(s.cases) == 200 and s.keys == ("payload.mass", "trajectory.duration")
    spec = s.case(199)
    assert spec["payload"] == {"link": "barbell", "shape": "point", "mass": 40.0}
    assert spec["trajectory"]["duration"] == 2.5 and spec["solver"]["max_iter"] == 500
