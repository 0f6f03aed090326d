"""The benchmarks' Python side as a package, run from the repository root
(`python3 -m bench.solve`; bench/Makefile does), so that they import each
other and the tools (`from tools import compare_casadi`) without path edits."""
