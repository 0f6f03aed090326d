#!/bin/sh
# check_symbols.sh HARNESS - the harness must call the wheel's precompiled
# Pinocchio algorithms, not copies instantiated from the headers with our
# flags: each must be an undefined symbol of the binary (resolved in
# libpinocchio_default.so), none a defined one.
bin=$1
undef=$(nm -C -u "$bin") || exit 1
defined=$(nm -C --defined-only "$bin") || exit 1
status=0
for f in 'pinocchio::impl::rnea<' 'pinocchio::impl::computeRNEADerivatives<' \
         'pinocchio::crba<' 'pinocchio::aba<' 'pinocchio::impl::computeABADerivatives<'; do
    if ! printf '%s\n' "$undef" | grep -qF "$f"; then
        echo "bench: $bin does not call the precompiled ${f%<} of libpinocchio_default.so" >&2
        status=1
    fi
    if printf '%s\n' "$defined" | grep -F "$f" | grep -q ' [TtWw] '; then
        echo "bench: $bin holds its own instantiation of ${f%<}" >&2
        status=1
    fi
done
exit $status
