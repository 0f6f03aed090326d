#!/usr/bin/env python3
"""Fuzz harness of the URDF loader path: poe.Model.from_urdf_string (the
XML reader bindings/python/poe/_urdf.py, then the C builder through cffi)
and the model's algorithms, export-c included.

The invariant: any input either gives a Model or raises poe.ModelError
with a message; on a Model, every algorithm at a rest state and at a state
from the input returns finite arrays or raises ValueError with a message.
Any other exception (IndexError, KeyError, TypeError, RecursionError, ...)
or a crash is a bug.

Runs under atheris (libFuzzer for Python; `pip install atheris`) with
libFuzzer's arguments, e.g.

    PYTHONPATH=build/cc-double/python python3 tests/fuzz/fuzz_urdf.py \\
        -max_total_time=10 build/fuzz/corpus/urdf tests/fuzz/corpus/urdf

and without atheris as a seeded mutation loop over the corpus (the same
arguments: -max_total_time, -runs, -seed, -artifact_prefix, -dict, corpus
directories; -merge=1 copies the corpus). Replay of single files: give
their paths (as libFuzzer does).
"""
from __future__ import annotations

import hashlib
import math
import os
import random
import sys
import time
import warnings
from typing import Callable, List, Sequence

import numpy as np

if __name__ == "__main__":
    try:
        import atheris  # type: ignore[import-not-found]
    except ImportError:  # the mutation loop below
        atheris = None
    if atheris is not None and os.environ.get("POE_FUZZ_NO_ATHERIS") != "1":
        with atheris.instrument_imports(include=["poe"]):  # coverage of poe's Python code
            import poe
    else:
        atheris = None
        import poe
else:  # imported by the tests (tests/python/test_fuzz_corpus.py): the check only
    import poe


def _state(data: bytes, n: int, k: int, scale: float) -> np.ndarray:
    """n numbers from the input's bytes (a deterministic state)."""
    raw = hashlib.sha256(data + bytes([k])).digest() * (1 + n // 32)
    return np.array([(raw[i] - 128) / 32.0 * scale for i in range(n)], dtype=np.float64)


def _finite(x: object, what: str) -> None:
    a = np.asarray(x, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise AssertionError(f"{what}: a result is not finite")


def _call(f: Callable[[], object], what: str) -> None:
    """f() returns finite numbers or raises ValueError with a message."""
    try:
        out = f()
    except ValueError as e:
        if not str(e):
            raise AssertionError(f"{what}: ValueError without a message") from e
        return
    _finite(out, what)


def check(data: bytes) -> None:
    """The invariant on one input (raises on a bug)."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", poe.ModelWarning)
            model = poe.Model.from_urdf_string(data, "<fuzz>")
    except poe.ModelError as e:
        if not str(e):
            raise AssertionError("ModelError without a message") from e
        return
    if not all(str(w.message) for w in caught):
        raise AssertionError("a warning without a message")
    n = model.nq
    z = np.zeros(n)
    q, qd, qdd = (_state(data, n, k, s) for k, s in enumerate((2.0, 3.0, 6.0)))
    for state, name in ((( z, z, z), "rest"), ((q, qd, qdd), "state")):
        a, b, c = state
        _call(lambda: model.inverse_dynamics(a, b, c), f"inverse_dynamics at {name}")
        _call(lambda: model.gravity_torque(a), f"gravity_torque at {name}")
        _call(lambda: model.mass_matrix(a), f"mass_matrix at {name}")
        _call(lambda: model.forward_dynamics(a, b, c), f"forward_dynamics at {name}")
        _call(lambda: model.inverse_dynamics_derivatives(a, b, c),
              f"inverse_dynamics_derivatives at {name}")
        _call(lambda: model.frame_pose(a, model.link_names[-1]), f"frame_pose at {name}")
        _call(lambda: model.jacobian(a, model.link_names[-1]), f"jacobian at {name}")
    text = model.export_c("fuzzed")
    if "static const poe_model fuzzed" not in text:
        raise AssertionError("export_c: no initializer")


def TestOneInput(data: bytes) -> None:  # noqa: N802 - atheris' name
    check(data)


# ------------------------------------------------- without atheris: mutation

TOKENS = [b"<robot name=\"r\">", b"</robot>", b"<link name=\"", b"\"/>", b"</link>",
          b"<joint name=\"", b"\" type=\"revolute\">", b"\" type=\"prismatic\">",
          b"\" type=\"fixed\">", b"\" type=\"continuous\">", b"\" type=\"floating\">",
          b"</joint>", b"<parent link=\"", b"<child link=\"", b"<origin xyz=\"", b" rpy=\"",
          b"<axis xyz=\"", b"<limit lower=\"", b" upper=\"", b" effort=\"", b" velocity=\"",
          b"<inertial>", b"</inertial>", b"<mass value=\"", b"<inertia ixx=\"", b" ixy=\"",
          b" ixz=\"", b" iyy=\"", b" iyz=\"", b" izz=\"", b"<dynamics damping=\"",
          b" friction=\"", b"<!--", b"-->", b"<![CDATA[", b"]]>", b"&amp;", b"&#0;",
          b"<?xml version=\"1.0\" encoding=\"utf-16\"?>", b"<xacro:macro>", b"\xff\xfe",
          b"\x00", b"\xc3\x28"]
NUMBERS = [b"0", b"-0", b"1", b"-1", b"nan", b"inf", b"-inf", b"1e309", b"1e-320", b"1e300",
           b"-1e300", b"3.141592653589793", b"1e-12", b"0x10", b"1_0", b"", b"1 2", b"1 2 3 4",
           b"+.5", b"5e-324", b"1.7976931348623157e308"]


def _mutate(rng: random.Random, data: bytes, corpus: Sequence[bytes],
            tokens: Sequence[bytes]) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        op = rng.randrange(8)
        pos = rng.randint(0, len(b))
        if op == 0 and b:
            b[min(pos, len(b) - 1)] ^= 1 << rng.randrange(8)
        elif op == 1:
            b[pos:pos] = bytes([rng.randrange(256)])
        elif op == 2 and b:
            del b[pos:pos + rng.randint(1, 16)]
        elif op == 3 and b:
            end = min(len(b), pos + rng.randint(1, 64))
            b[pos:pos] = b[pos:end]
        elif op == 4:
            b[pos:pos] = rng.choice(tokens)
        elif op == 5:  # a number replaced by an edge value
            digits = [i for i, c in enumerate(b) if chr(c) in "0123456789"]
            if digits:
                i = rng.choice(digits)
                j = i
                while j < len(b) and chr(b[j]) in "0123456789.e-+":
                    j += 1
                b[i:j] = rng.choice(NUMBERS)
        elif op == 6 and corpus:  # splice another input
            other = rng.choice(corpus)
            cut = rng.randint(0, len(other))
            b = b[:pos] + bytearray(other[cut:])
        elif op == 7 and b:  # duplicate an element (a deeper or wider tree)
            start = b.rfind(b"<", 0, pos)
            end = b.find(b">", pos)
            if 0 <= start < end:
                b[end + 1:end + 1] = b[start:end + 1]
    return bytes(b)[:1 << 16]


def _read_dict(path: str) -> List[bytes]:
    out = []
    with open(path, "rb") as f:
        for line in f:
            line = line.strip()
            if line.startswith(b'"') and line.endswith(b'"'):
                out.append(line[1:-1].decode("unicode_escape").encode("latin-1"))
    return out


def _files(paths: Sequence[str]) -> List[str]:
    out = []
    for p in paths:
        if os.path.isdir(p):
            out += sorted(os.path.join(p, f) for f in os.listdir(p) if not f.startswith("."))
        elif os.path.isfile(p):
            out.append(p)
    return out


def _fallback(argv: Sequence[str]) -> int:
    opts = {a.split("=", 1)[0][1:]: a.split("=", 1)[1] for a in argv if a.startswith("-")
            and "=" in a}
    paths = [a for a in argv if not a.startswith("-")]
    seconds = float(opts.get("max_total_time", 0) or 0)
    runs = int(opts.get("runs", -1))
    prefix = opts.get("artifact_prefix", "./")
    tokens = TOKENS + (_read_dict(opts["dict"]) if "dict" in opts else [])
    dirs = [p for p in paths if os.path.isdir(p)]
    if paths and not dirs or opts.get("merge") == "1":  # replay, or copy for a merge
        files = _files(paths if not dirs else paths[1:])
        for path in files:
            with open(path, "rb") as f:
                check(f.read())
        if opts.get("merge") == "1" and dirs:
            import shutil
            for path in files:
                with open(path, "rb") as f:
                    name = hashlib.sha1(f.read()).hexdigest()
                shutil.copy(path, os.path.join(dirs[0], name))
        print(f"stat::number_of_executed_units: {len(files)}")
        return 0
    corpus = []
    for path in _files(paths):
        with open(path, "rb") as f:
            corpus.append(f.read())
    if not corpus:
        corpus = [b'<robot name="r"><link name="a"/></robot>']
    rng = random.Random(int(opts.get("seed", 1)))
    done = 0
    start = time.monotonic()
    for data in corpus:
        check(data)
        done += 1
    while (runs < 0 or done < runs) and (seconds <= 0 or time.monotonic() - start < seconds):
        if runs < 0 and seconds <= 0:
            break
        data = _mutate(rng, rng.choice(corpus), corpus, tokens)
        try:
            check(data)
        except Exception:  # noqa: BLE001 - every other exception is the finding
            name = prefix + "crash-" + hashlib.sha1(data).hexdigest()
            with open(name, "wb") as f:
                f.write(data)
            print(f"Test unit written to {name}", file=sys.stderr)
            raise
        done += 1
    print(f"stat::number_of_executed_units: {done}")
    print(f"(mutation loop without atheris, {time.monotonic() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    if atheris is not None:
        atheris.Setup(sys.argv, TestOneInput)
        atheris.Fuzz()
    else:
        sys.exit(_fallback(sys.argv[1:]))
