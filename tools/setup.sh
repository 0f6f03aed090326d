#!/bin/sh
# Installs what poe's build, tests and demo need on a fresh Debian 12
# machine (run as root: apt-get and pip). Safe to run again.
set -eu
export DEBIAN_FRONTEND=noninteractive
need=""
# qemu-system-arm: make firmware-test boots the Cortex-M4F firmware on it.
# chromium: tests/python/test_page.py opens make demo's results page headless.
for pkg in clang libclang-rt-14-dev gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm \
           valgrind pkg-config coinor-libipopt-dev liblapack-dev libblas-dev chromium; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need="$need $pkg"
done
if [ -n "$need" ]; then
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $need >/dev/null
fi
# pip and the Python headers (the package compiles a C extension), where the
# interpreter lacks them (Debian's own python3).
py=""
python3 -m pip --version >/dev/null 2>&1 || py="$py python3-pip"
python3 -c 'import os, sysconfig; assert os.path.isfile(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' \
    >/dev/null 2>&1 || py="$py python3-dev"
if [ -n "$py" ]; then
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $py >/dev/null
fi
# The Python front end (bindings/python) and its tests (tests/python): cffi and
# numpy to build and run it, setuptools and wheel for make test's offline build
# (pip install --no-build-isolation), pytest, and the independent reference,
# Pinocchio with example-robot-data; CasADi and SciPy as the other references
# of the tests (the optimizer, B-splines). poe render and poe plot (make demo):
# OpenCV (headless) to draw and write MPEG-4 video, imageio-ffmpeg for its
# ffmpeg with libx264 (H.264 video, which browsers play), matplotlib.
# poe sweep (docs/sweeps.md): pyarrow for the data set's Parquet table, Dask's
# distributed scheduler for clusters (the tests run a LocalCluster).
# make fuzz: atheris (libFuzzer for Python) for the URDF loader's harness.
PIP_BREAK_SYSTEM_PACKAGES=1 python3 -m pip install --quiet --disable-pip-version-check \
    --root-user-action=ignore "cffi>=1.15" "numpy>=1.22" "setuptools>=64" wheel pytest \
    casadi==3.8.2 "scipy>=1.10" pin==4.1.0 example-robot-data==6.0.0 \
    "opencv-python-headless>=4.6,<6" "matplotlib>=3.5" "imageio-ffmpeg>=0.4.9" \
    pyarrow==26.0.1 "dask[distributed]==2026.11.0" atheris==3.0.0
