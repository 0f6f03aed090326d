#!/bin/sh
# Installs what poe's build, tests and demo need on a fresh Debian 12
# machine (run as root: apt-get and pip). Safe to run again.
set -eu
export DEBIAN_FRONTEND=noninteractive
need=""
for pkg in clang libclang-rt-14-dev gcc-arm-none-eabi libnewlib-arm-none-eabi valgrind \
           pkg-config coinor-libipopt-dev liblapack-dev libblas-dev; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need="$need $pkg"
done
if [ -n "$need" ]; then
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $need >/dev/null
fi
