#!/bin/sh
# The Python tests, as one entry of tests/run_tests.sh: builds the package
# bindings/python into $BUILD/python (pip, offline: no build isolation, no
# dependencies), runs pytest on tests/python against it, and ends with
# "pytest: P passed, F failed" (with --build-only: builds, and stops).
# Environment (set by the Makefile):
#   BUILD         build directory of the C library (default build/cc-double)
#   PYTEST        0: print a "skipped" summary and stop (FLOAT=1, other compilers)
#   PYTEST_WHY    why it is skipped
#   MAX_JOINTS    POE_MAX_JOINTS of the build, passed to the package build
#   PYTHON        the interpreter (default python3)
#   PYTEST_PRELOAD  LD_PRELOAD for pytest only (make test-py-asan: libasan)
#   PYTEST_ARGS   more pytest arguments (make test-py-asan: --ignore=...)
set -u
BUILD=${BUILD:-build/cc-double}
PYTHON=${PYTHON:-python3}
if [ "${PYTEST:-1}" != 1 ]; then
    echo "pytest: 0 passed, 0 failed, skipped (${PYTEST_WHY:-PYTEST=0})"
    exit 0
fi
out="$BUILD/python"
mkdir -p "$BUILD"
log="$BUILD/python-build.log"
if ! POE_MAX_JOINTS="${MAX_JOINTS:-}" "$PYTHON" -m pip install --quiet --disable-pip-version-check \
        --no-deps --no-build-isolation --upgrade --target "$out" ./bindings/python \
        >"$log" 2>&1; then
    cat "$log"
    echo "FAIL: the Python package did not build (pip install ./bindings/python; log above)"
    echo "pytest: 0 passed, 1 failed"
    exit 1
fi
[ "${1:-}" = --build-only ] && exit 0
xml="$BUILD/pytest.xml"
rm -f "$xml"
env ${PYTEST_PRELOAD:+LD_PRELOAD="$PYTEST_PRELOAD"} PYTHONPATH="$out" POE_TESTS_REQUIRE_PIN=1 \
    POE_LIBPOE_A="$BUILD/libpoe.a" "$PYTHON" -m pytest -q -p no:cacheprovider --junitxml="$xml" \
    ${PYTEST_ARGS:-} tests/python
rc=$?
counts=$("$PYTHON" - "$xml" <<'EOF'
import sys, xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except (OSError, ET.ParseError):
    print("0 0 0")
    sys.exit()
suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
n = lambda k: sum(int(s.get(k, 0)) for s in suites)
failed = n("failures") + n("errors")
print(n("tests") - failed - n("skipped"), failed, n("skipped"))
EOF
)
set -- $counts
passed=$1 failed=$2 skipped=$3
if [ "$rc" -ne 0 ] && [ "$failed" -eq 0 ]; then
    echo "FAIL: pytest exited with status $rc"
    failed=1
fi
[ "$skipped" -eq 0 ] || echo "pytest: $skipped tests were skipped"
echo "pytest: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
