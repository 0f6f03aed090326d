"""The repository's tools as a package, run from the repository root:
`python3 -m tools.compare_casadi`, `python3 -m tools.make_golden_motions`;
the tests and the benchmarks import them (`from tools import compare_casadi`)."""
