"""The `poe` command line as documented: every flag of every subcommand is
run by a test (this file runs those the others do not, on a two-joint arm
solved in a fraction of a second), every flag that README.md and docs/*.md
show exists, and outputs are checked before the work that writes them."""
from __future__ import annotations

import ast
import math
import re
from pathlib import Path
from typing import Dict, Set

import pytest

import poe
import poe.cli
from conftest import ROOT, run_cli
from poe import _cproblem
from test_problem import TWO_LINK, _toml

pytestmark = pytest.mark.skipif(not _cproblem.HAVE_OPTIMIZER, reason="built without Ipopt")

ARM = {"model": {"urdf": "two.urdf"},
       "trajectory": {"degree": 3, "control_points": 6, "duration": 1.2},
       "start": {"q": [0.0, 0.0]}, "goal": {"q": {"j1": -1.0, "j2": 1.2}},
       "limits": {"velocity": True, "check_points": 20}}


@pytest.fixture(scope="module")
def arm(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with two.urdf, p.toml and its result r.npz."""
    d = tmp_path_factory.mktemp("arm")
    (d / "two.urdf").write_text(TWO_LINK)
    (d / "p.toml").write_text(_toml(ARM))
    assert run_cli("solve", d / "p.toml", "-o", d / "r.npz", "--quiet").code == 0
    return d


def test_solve_with_every_option(arm: Path) -> None:
    r = run_cli("solve", arm / "p.toml", "-o", arm / "result", "--rate", "250", "--max-iter",
                "100", "--verify", "--verify-step", "0.002")
    assert r.code == 0, r.err
    assert "iter" in r.out and "Solve_Succeeded" in r.out
    assert (arm / "result").is_file() and not (arm / "result.npz").exists()  # as named
    assert f"wrote {arm / 'result'} ({math.ceil(250 * 1.2) + 1} samples at 250 Hz)" in r.out
    assert "forward simulation (RK4, 2 ms," in r.out
    drift = [float(x) for x in re.findall(r"max ([0-9.e+-]+)", r.out)]
    assert len(drift) == 2 and max(drift) < 1e-4, r.out
    assert poe.Result.load(arm / "result").t.size == 301


def test_max_iter_and_quiet(arm: Path, tmp_path: Path) -> None:
    r = run_cli("solve", arm / "p.toml", "-o", tmp_path / "r.npz", "--quiet", "--max-iter", "2")
    assert r.code == 3 and "iter " not in r.out and "Maximum_Iterations_Exceeded" in r.out
    assert poe.Result.load(tmp_path / "r.npz").iterations == 2


def test_outputs_are_checked_before_the_work(arm: Path, tmp_path: Path) -> None:
    for args, message in [
            (("solve", arm / "p.toml", "-o", tmp_path / "nodir" / "x.npz"),
             f"-o {tmp_path / 'nodir' / 'x.npz'}: the folder {tmp_path / 'nodir'} does not exist"),
            (("solve", arm / "p.toml", "-o", tmp_path), "is a directory, not a file"),
            (("solve", arm / "p.toml", "-o", tmp_path / "r.npz", "--verify-step", "0.01"),
             "--verify-step is the step of --verify: give both"),
            (("render", arm / "r.npz", "--strip", tmp_path / "no" / "s.png"), "does not exist"),
            (("plot", arm / "r.npz", "-o", tmp_path / "no" / "p.png"), "does not exist"),
            (("export-c", arm / "two.urdf", "-o", tmp_path / "no" / "m.h"), "does not exist"),
            (("export-motion", arm / "r.npz", "-o", tmp_path / "no" / "m.h"), "does not exist")]:
        r = run_cli(*args)
        assert r.code == 1 and r.out == "" and message in r.err, (args, r.err)
        assert len(r.err.splitlines()) == 1
    for option, bad in [("--rate", "0"), ("--rate", "-1"), ("--rate", "inf"), ("--rate", "fast"),
                        ("--max-iter", "0"), ("--max-iter", "2.5"), ("--verify-step", "-1")]:
        with pytest.raises(SystemExit) as e:
            run_cli("solve", arm / "p.toml", "-o", tmp_path / "r.npz", option, bad)
        assert e.value.code == 2


def test_export_c_options(arm: Path) -> None:
    r = run_cli("export-c", arm / "two.urdf", "-o", arm / "two.h", "--name", "two_arm",
                "--gravity", "0", "0", "-1.62")
    assert r.code == 0, r.err
    text = (arm / "two.h").read_text()
    assert "static const poe_model two_arm = {" in text
    assert ".gravity = {0, 0, -1.6200000000000001}," in text


def test_render_and_plot_options(arm: Path) -> None:
    pytest.importorskip("cv2")
    pytest.importorskip("matplotlib")
    r = run_cli("render", arm / "r.npz", "-o", arm / "v.mp4", "--strip", arm / "s.png",
                "--snapshots", "3", "--view", "side", "--fps", "5", "--speed", "2", "--size",
                "96x64", "--compare", "initial", "--trail", "tip", "--codec", "mp4v",
                "--model", arm / "two.urdf")
    assert r.code == 0, r.err
    frames = int(re.search(r"(\d+) frames of \d+x64 at 5 fps", r.out).group(1))
    assert 3 <= frames <= 5, r.out  # 1.2 s at twice the speed, 5 fps (7 at real time)
    assert (arm / "v.mp4").stat().st_size > 0 and "3 snapshots a row" in r.out
    r = run_cli("render", arm / "r.npz", "--strip", arm / "c.png", "--compare", arm / "r.npz",
                "--trail", "--view", "front")
    assert r.code == 0 and (arm / "c.png").is_file(), r.err
    r = run_cli("plot", arm / "r.npz", "-o", arm / "p.png", "--model", arm / "two.urdf")
    assert r.code == 0 and (arm / "p.png").stat().st_size > 0, r.err


def test_sweep_and_primitives_options(arm: Path) -> None:
    (arm / "s.toml").write_text('[sweep]\nproblem = "p.toml"\n[[axis]]\nkey = "goal.q.j1"\n'
                                "values = [-1.1, -1.0, -0.9, -0.8, -0.7, -0.6]\n")
    r = run_cli("sweep", arm / "s.toml", "-o", arm / "ds", "--workers", "1", "--no-warm-start",
                "--quiet")
    assert r.code == 0 and "[" not in r.out and "6 converged" in r.out, (r.out, r.err)
    assert set(poe.dataset.load(arm / "ds")["warm_start"]) == {"none"}
    r = run_cli("sweep", arm / "s.toml", "-o", arm / "ds", "--retry-failed")
    assert r.code == 0 and "6 were done before" in r.out, r.out
    r = run_cli("primitives", arm / "ds", "-k", "1", "-o", arm / "prim.npz", "--holdout", "0.34",
                "--seed", "2", "--evaluate", "0")
    assert r.code == 0, r.err
    assert "from 4 converged cases (2 held out)" in r.out and (arm / "prim.json").is_file()


# ---------------------------------------------------------------- the guards

def parser_options() -> Dict[str, Set[str]]:
    """Each subcommand's option strings (-h, --help aside)."""
    ap, _ = poe.cli.parser()
    sub = next(a for a in ap._actions if a.dest == "command")
    return {name: {s for a in p._actions for s in a.option_strings} - {"-h", "--help"}
            for name, p in sub.choices.items()}


def _strings(node: ast.AST) -> list:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, (ast.List, ast.Tuple)):
        return [s for e in node.elts for s in _strings(e)]
    if isinstance(node, ast.Starred):
        return _strings(node.value)
    return []


def flags_run_by_tests(commands: Set[str]) -> Dict[str, Set[str]]:
    """The options each subcommand is given in the tests' CLI runs: calls of
    run_cli/cli/poe_cli, and argument lists with "poe" then the command."""
    seen: Dict[str, Set[str]] = {c: set() for c in commands}
    for path in sorted(Path(__file__).parent.glob("test_*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.Call):
                continue
            args = [s for a in node.args for s in _strings(a)]
            name = getattr(node.func, "id", getattr(node.func, "attr", ""))
            if name not in ("run_cli", "cli", "poe_cli"):
                if "poe" not in args or args.index("poe") + 1 >= len(args):
                    continue
                args = args[args.index("poe") + 1:]
            if args and args[0] in commands:
                seen[args[0]] |= {a for a in args[1:] if re.match(r"-[-a-z]", a)}
    return seen


def test_every_flag_is_run_by_a_test() -> None:
    options = parser_options()
    seen = flags_run_by_tests(set(options))
    ap, _ = poe.cli.parser()
    sub = next(a for a in ap._actions if a.dest == "command")
    for command, parser in sub.choices.items():
        for action in parser._actions:
            strings = set(action.option_strings) - {"-h", "--help"}
            if strings:
                assert strings & seen[command], f"poe {command} {'/'.join(sorted(strings))}: " \
                    "no test runs it"


DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
        ROOT / "bindings" / "python" / "README.md"]


def documented_flags() -> Dict[str, Set[str]]:
    """The flags that the documentation gives each `poe COMMAND`: on a line
    of a fenced or indented code block (with the lines that continue it,
    indented deeper), or in a `code span`, after the command."""
    out: Dict[str, Set[str]] = {}
    commands = set(parser_options())
    for path in DOCS:
        text = path.read_text()
        pieces = re.findall(r"```[a-z]*\n(.*?)```", text, re.S)
        lines = [ln for block in pieces for ln in block.splitlines()]
        prose = re.sub(r"```.*?```", "", text, flags=re.S)
        lines += re.findall(r"`([^`\n]*poe [^`\n]*)`", prose)
        lines += [m.replace("\n", " ") for m in
                  re.findall(r"^ {4}poe [^\n]*(?:\n {5,}[^\n]*)*", prose, re.M)]
        for line in lines:
            for m in re.finditer(r"\bpoe ([a-z][a-z-]*)((?: +[^ #]+)*)", line.split("#")[0]):
                if m.group(1) in commands:
                    out.setdefault(m.group(1), set()).update(
                        re.findall(r"(?<![\w-])(--?[a-z][a-z-]*)", m.group(2)))
    return out


def test_documented_flags_exist() -> None:
    options = parser_options()
    documented = documented_flags()
    assert {"solve", "render", "export-motion", "sweep"} <= set(documented)
    assert {"--verify", "--verify-step", "--max-iter"} <= documented["solve"]
    for command, flags in documented.items():
        unknown = flags - options[command]
        assert not unknown, f"the documentation shows poe {command} {sorted(unknown)}, which " \
            "its parser does not have"


def test_no_subcommand_prints_the_help() -> None:
    r = run_cli()
    assert r.code == 2 and "export-motion" in r.err and "solve" in r.err

