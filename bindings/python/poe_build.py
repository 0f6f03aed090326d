"""cffi builder (API mode, out-of-line) for poe._poe_cffi.

The extension compiles the repository's C core (../../libpoe/*.c with
../../include), the optimizer (../../libpoe/opt/*.c) when Ipopt is there,
and the glue (glue/*.c: the loops over N states, the Model's lock, the
batch kernels; glue/poepy.h). Its declarations (cdef) are the C
preprocessor's output of the public headers and glue/poepy.h, with the
macros and array sizes of this build, so they cannot drift from the C.

Build with `pip install ./bindings/python` (or `pip install -e`); run from
any working directory: source paths are made relative to it, as setuptools
rejects absolute ones. Environment of the build: POE_MAX_JOINTS=N sizes the
C structs for bigger models (the default of poe/config.h is 64);
POE_NO_AVX2=1 leaves out the AVX2 and AVX-512 builds of the batch kernel;
POE_NO_IPOPT=1 leaves out the optimizer.
"""
from __future__ import annotations

import glob
import os
import re
import shlex
import subprocess
import sysconfig
from typing import Dict, List, Optional, Sequence

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
LIBPOE = os.path.join(ROOT, "libpoe")
INCLUDE = os.path.join(ROOT, "include")
GLUE = os.path.join(HERE, "glue")

if not os.path.isfile(os.path.join(INCLUDE, "poe", "poe.h")):
    raise RuntimeError(
        f"poe's C sources are not at {ROOT}: build the Python package from a checkout of the "
        "repository (pip install ./bindings/python), not from a copy of bindings/python alone")

Flags = Dict[str, List[str]]


def _rel(path: str) -> str:
    return os.path.relpath(path, os.getcwd())


def _ipopt_flags() -> Optional[Flags]:
    """Compiler and linker arguments of Ipopt from pkg-config, or None."""
    try:
        cflags, libs = (subprocess.run(["pkg-config", what, "ipopt"], capture_output=True,
                                       text=True, check=True).stdout
                        for what in ("--cflags", "--libs"))
    except (OSError, subprocess.CalledProcessError):
        return None
    out: Flags = {"include_dirs": [], "extra_compile_args": [], "libraries": [],
                  "library_dirs": [], "extra_link_args": []}
    for f in shlex.split(cflags):
        (out["include_dirs"].append(f[2:]) if f.startswith("-I")
         else out["extra_compile_args"].append(f))
    for f in shlex.split(libs):
        if f.startswith("-l"):
            out["libraries"].append(f[2:])
        elif f.startswith("-L"):
            out["library_dirs"].append(f[2:])
        else:
            out["extra_link_args"].append(f)
    return out


# The macros every source is compiled with, and the cdef is read with.
_MAX_JOINTS = os.environ.get("POE_MAX_JOINTS", "").strip()
if _MAX_JOINTS and not _MAX_JOINTS.isdigit():
    raise RuntimeError(f"POE_MAX_JOINTS={_MAX_JOINTS!r} is not a number")
# The batch kernel (libpoe/rnea_lanes.c, and its AVX2 and AVX-512 builds in
# glue/): 8 states per pass.
DEFINES = [("POE_LANES", "8")] + ([("POE_MAX_JOINTS", _MAX_JOINTS)] if _MAX_JOINTS else []) + \
    ([("POEPY_NO_AVX2", "1")] if os.environ.get("POE_NO_AVX2") else [])
IPOPT = None if os.environ.get("POE_NO_IPOPT") else _ipopt_flags()
HEADERS = ["poe/poe.h"] + (["poe/opt.h"] if IPOPT else []) + ["poepy.h"]

# An integer constant expression of other macros: what cdef's "#define X ..." takes.
_INTEGER_MACRO = re.compile(r"#define ((?:POE|POEPY)_[A-Z0-9_]+) ([A-Z0-9_ ()+*-]+)$")


def _preprocess(extra: Sequence[str]) -> str:
    """The C preprocessor's output of HEADERS with DEFINES (cc -E)."""
    cc = shlex.split(os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc")
    cmd = cc + ["-E", "-std=c99", f"-I{INCLUDE}", f"-I{GLUE}", *extra] + \
        [f"-D{k}={v}" for k, v in DEFINES] + ["-"]
    text = "".join(f'#include "{h}"\n' for h in HEADERS)
    try:
        return subprocess.run(cmd, input=text, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise RuntimeError(f"the C preprocessor ({' '.join(cmd)}) failed on the headers: "
                           f"{getattr(e, 'stderr', '') or e}") from None


def cdef() -> str:
    """The declarations of HEADERS for cffi: the preprocessed text, every
    integer macro as "#define NAME ..." (cffi asks the compiler for its
    value), and the Python callback of the optimizer's progress."""
    macros = sorted({m.group(1) for line in _preprocess(["-dM"]).splitlines()
                     if (m := _INTEGER_MACRO.match(line.strip()))})
    text = _preprocess(["-P"]) + "".join(f"#define {name} ...\n" for name in macros)
    if IPOPT:
        text += 'extern "Python" int poepy_progress(void *user, int iter, double cost, ' \
                'double violation);\n'
    return text


_ipopt: Flags = IPOPT or {"include_dirs": [], "extra_compile_args": [], "libraries": [],
                          "library_dirs": [], "extra_link_args": []}
_sources = sorted(glob.glob(os.path.join(LIBPOE, "*.c"))) + \
    sorted(glob.glob(os.path.join(GLUE, "*.c"))) + \
    (sorted(glob.glob(os.path.join(LIBPOE, "opt", "*.c"))) if IPOPT else [])

ffibuilder = FFI()
ffibuilder.cdef(cdef())
ffibuilder.set_source(
    "poe._poe_cffi",
    "".join(f'#include "{h}"\n' for h in HEADERS),
    sources=[_rel(p) for p in _sources],
    include_dirs=[_rel(INCLUDE), _rel(LIBPOE), _rel(GLUE)] + _ipopt["include_dirs"],
    depends=[_rel(p) for p in sorted(glob.glob(os.path.join(INCLUDE, "poe", "*.h")))
             + sorted(glob.glob(os.path.join(GLUE, "*.h")))
             + sorted(glob.glob(os.path.join(LIBPOE, "**", "*.h"), recursive=True))
             + [os.path.join(LIBPOE, "rnea_lanes.c")]],
    define_macros=DEFINES,
    extra_compile_args=["-O3"] + _ipopt["extra_compile_args"],  # -O3 as the Makefile's core
    libraries=["m", "pthread"] + _ipopt["libraries"],
    library_dirs=_ipopt["library_dirs"],
    extra_link_args=_ipopt["extra_link_args"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
