# bench/Makefile - poe against Pinocchio, side by side in one process.
# Run by the top-level `make bench` ($(MAKE) -s -C bench). bench/README.md has the method.
#
#   make -C bench          build, check agreement, time, count instructions, and
#                          rewrite the "Core dynamics vs Pinocchio" section of RESULTS.md
#   make -C bench check    agreement of poe and Pinocchio only
#   make -C bench time     timing only (table on stderr, records in build/bench/time.tsv)
#   make -C bench count    instruction counts only (callgrind)
#   make -C bench time ALGOS=crba,crba_world
#                          time (or count) some algorithms only
#   make -C bench profile MODEL=talos ALGO=crba LIB=poe
#                          callgrind profile of one function, annotated per function and line
#   make -C bench sweep    poe sweep: cases/s with 1 and 2 workers, warm starts, primitives
#   make -C bench overhead
#                          the Python front end: inverse_dynamics vs pin.rnea, batch vs loop
#   make -C bench anchors  reference optima of minimum-effort problems without poe
#                          (collocation multi-start, Crocoddyl), data/anchors.json
#   make -C bench POE_OPT=-O3
#                          poe built with OPT=-O3 instead of the top-level default (its own
#                          build directories; prints the table, leaves RESULTS.md alone)
#
# Needs the PyPI wheels pin, cmeel-eigen and cmeel-urdfdom-headers (Pinocchio,
# its headers, example-robot-data) and cmake; valgrind for the instruction
# counts. Without them the bench says what is missing and stops, with status 0.

ROOT     := ..
OUT      := $(ROOT)/build/bench
PYTHON   ?= python3
CXX      ?= g++
CMEEL    := $(shell $(PYTHON) -m cmeel cmake 2>/dev/null)

# poe: the top-level Makefile's library with its own flags, in double, plus -g
# (which does not change the generated code; callgrind_annotate uses it).
# POE_OPT overrides the top-level OPT; such a variant does not write
# RESULTS.md. Each compiler and variant gets its own directory under
# build/bench, e.g. build/bench/cc/ or build/bench/cc-O3/ (the lib, the
# harness, the records), so that switching never links stale objects.
POE_OPT   ?=
empty     :=
space     := $(empty) $(empty)
CONFIG    := $(notdir $(firstword $(CC)))$(subst $(space),,$(strip $(POE_OPT)))
DIR       := $(OUT)/$(CONFIG)
POE_BUILD := build/bench/$(CONFIG)/poe
POE_VARS  := BUILD=$(POE_BUILD) FLOAT=0 EXTRA_CFLAGS=-g $(if $(POE_OPT),OPT='$(POE_OPT)')
POE_LIB   := $(ROOT)/$(POE_BUILD)/libpoe.a
POE_MAKE  := $(MAKE) -s --no-print-directory -C $(ROOT) $(POE_VARS)

HARNESS_DIR := $(DIR)/harness
TIME_TSV    := $(DIR)/time.tsv
CG_DIR      := $(DIR)/callgrind
HARNESS     := $(HARNESS_DIR)/poe_vs_pinocchio
# The harness's own flags: no -march (the wheel is SSE2, and Eigen's alignment
# of Model/Data must agree with it); on x86-64 no AVX-512, for valgrind 3.19.
BENCH_CXXFLAGS := -O3 -DNDEBUG $(if $(filter x86_64,$(shell uname -m)),-mno-avx512f)

# One core, the last, if taskset exists.
TASKSET := $(if $(shell command -v taskset 2>/dev/null),taskset -c $(shell echo $$(( $$(nproc) - 1 ))))
VALGRIND := $(shell command -v valgrind 2>/dev/null)
# Under valgrind, glibc's memset would use `rep stosb`, which callgrind counts
# once per byte: make it use vector stores, as counted code would.
CG_ENV   := GLIBC_TUNABLES=glibc.cpu.x86_rep_stosb_threshold=0x7fffffff:glibc.cpu.x86_rep_movsb_threshold=0x7fffffff
CALLS    ?= 256
BATCHES  ?= 201
BATCH_MS ?= 1
# time and count: a comma-separated list of the harness's algorithms, or all.
ALGOS    ?=
ALGOS_FLAG := $(if $(ALGOS),--algos $(ALGOS))

# What is missing, if anything.
MISSING := $(if $(CMEEL),,the PyPI package pin ($(PYTHON) -m cmeel cmake fails))
ifneq ($(CMEEL),)
MISSING += $(if $(wildcard $(CMEEL)/lib/cmake/pinocchio/pinocchioConfig.cmake),,pinocchio's CMake files (pip install pin))
MISSING += $(if $(wildcard $(CMEEL)/include/eigen3/Eigen/Core),,the Eigen headers (pip install cmeel-eigen))
MISSING += $(if $(wildcard $(CMEEL)/include/urdfdom_headers/urdf_model/model.h),,the urdfdom headers (pip install cmeel-urdfdom-headers))
MISSING += $(if $(wildcard $(CMEEL)/share/example-robot-data/robots/ur_description),,example-robot-data (pip install example-robot-data))
endif
MISSING += $(if $(shell command -v cmake 2>/dev/null),,cmake)
MISSING := $(strip $(MISSING))

.PHONY: all harness check time count results profile poe effort python solve examples sweep overhead \
        anchors optimal clean
.DEFAULT_GOAL := all

# Always delegated: the top-level Makefile knows when libpoe is out of date.
poe:
	@$(POE_MAKE) $(POE_BUILD)/libpoe.a

# The effort and its gradient: poe alone, needs no Pinocchio.
EFFORT := $(DIR)/effort
$(EFFORT): effort.c $(ROOT)/tests/check.h $(ROOT)/tests/golden.h poe
	@mkdir -p $(DIR)
	@$(CC) -std=c99 -O3 -I$(ROOT)/include -I$(ROOT)/tests effort.c $(POE_LIB) -lm -o $@
effort: $(EFFORT)
	@echo "bench: effort and gradient, UR5 ($(if $(TASKSET),$(TASKSET),not pinned))"
	@$(TASKSET) $(EFFORT) $(ROOT)/data/golden/ur5.txt > $(DIR)/effort.md
	@cat $(DIR)/effort.md
	@$(if $(POE_OPT),true,cd $(abspath $(ROOT)) && $(SECTION) "Effort and its exact gradient" $(ABS_DIR)/effort.md)

# poe's Python package built into $(DIR)/python, for solve and examples.
SOLVE_PY := $(DIR)/python
# The benchmarks' Python scripts are modules of the package bench, run from
# the repository root (python3 -m bench.solve), with the package above on
# PYTHONPATH; their arguments are absolute paths.
BENCH_PY = cd $(abspath $(ROOT)) && PYTHONPATH=$(abspath $(SOLVE_PY))
RESULTS  := $(abspath RESULTS.md)
ABS_DIR  := $(abspath $(DIR))
SECTION  = $(PYTHON) -m bench.results $(RESULTS)
python:
	@mkdir -p $(DIR)
	@$(PYTHON) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation \
	    --upgrade --target $(SOLVE_PY) $(ROOT)/bindings/python > $(DIR)/python-build.log 2>&1 \
	  || { cat $(DIR)/python-build.log; exit 1; }

# Motion optimization against CasADi + Ipopt: bench/solve.py (needs
# casadi; without it, it says so and the section is left alone). About 2 minutes.
solve: python
	@rm -f $(DIR)/solve.md
	@echo "bench: motion optimization vs CasADi ($(if $(TASKSET),$(TASKSET),not pinned))"
	@$(BENCH_PY) $(TASKSET) $(PYTHON) -m bench.solve --out $(ABS_DIR)/solve.md
	@if [ -s $(DIR)/solve.md ] && [ -z "$(POE_OPT)" ]; then \
	    $(BENCH_PY) $(SECTION) "Motion optimization" $(ABS_DIR)/solve.md; fi

# The paper's examples at full size: bench/examples.py on every
# problem file, in the package that `solve` builds. About 3 minutes.
examples: python
	@rm -f $(DIR)/examples.md
	@echo "bench: the paper's examples at full size"
	@$(BENCH_PY) $(TASKSET) $(PYTHON) -m bench.examples --out $(ABS_DIR)/examples.md
	@if [ -s $(DIR)/examples.md ] && [ -z "$(POE_OPT)" ]; then \
	    $(BENCH_PY) $(SECTION) "The paper's examples" $(ABS_DIR)/examples.md; fi

# Refinement and multi-start against the anchors: bench/optimal.py, each
# anchored problem as shipped, "auto", "auto" with 16 starts. Not pinned:
# the starts run on two workers. About 5 minutes on 2 cores.
optimal: python
	@rm -f $(DIR)/optimal.md
	@echo "bench: refinement and starts vs the anchors"
	@$(BENCH_PY) $(PYTHON) -m bench.optimal --out $(ABS_DIR)/optimal.md
	@if [ -s $(DIR)/optimal.md ] && [ -z "$(POE_OPT)" ]; then \
	    $(BENCH_PY) $(SECTION) "Optimal motions: refinement and starts" $(ABS_DIR)/optimal.md; fi

# Sweeps: the 200-case weightlifter payload x duration sweep with 1 and
# 2 workers, with and without warm starts, on Dask, and motion primitives on
# held-out cases (bench/sweep.py; needs pyarrow, and dask for its row). Not
# pinned: the workers need every core. About 7 minutes on 2 cores.
sweep: python
	@rm -f $(DIR)/sweep.md
	@echo "bench: sweeps and primitives ($$(nproc) cores, not pinned)"
	@$(BENCH_PY) $(PYTHON) -m bench.sweep --out $(ABS_DIR)/sweep.md
	@if [ -s $(DIR)/sweep.md ] && [ -z "$(POE_OPT)" ]; then \
	    $(BENCH_PY) $(SECTION) "Sweeps" $(ABS_DIR)/sweep.md; fi

# The Python front end: inverse_dynamics' per-call overhead against
# pin.rnea and its batch form against a loop of single calls (bench/python_overhead.py,
# in the package that `python` builds; it pins itself to the last core). Needs
# pin and example-robot-data, not cmake; without pin it says so. About 10 s.
overhead: python
	@echo "bench: Python front end, inverse_dynamics against pin.rnea and the batch form"
	@if $(PYTHON) -c "import pinocchio" 2>/dev/null; then \
	    $(BENCH_PY) $(PYTHON) -m bench.python_overhead $(if $(POE_OPT),,--results $(RESULTS)); \
	else echo "bench: overhead skipped, missing: the PyPI package pin"; fi

# Reference optima: bench/anchors/run.py solves the minimum-effort
# problems of its PLANS without poe (CasADi collocation multi-start; Crocoddyl
# on the Panda, in a venv of its own: Crocoddyl's wheel needs the Pinocchio it
# was built with, which is not the pin of tools/setup.sh), checks every motion
# with Pinocchio, runs poe beside them, and writes data/anchors.json. Not
# pinned: the multi-start uses two workers. About 30 minutes on 2 cores.
CROC_VENV ?= $(ROOT)/build/venv-croc
CROC_PY   := $(CROC_VENV)/bin/python
$(CROC_PY):
	@echo "bench: building Crocoddyl's venv in $(CROC_VENV) (PyPI)"
	@$(PYTHON) -m venv $(CROC_VENV)
	@$(CROC_PY) -m pip install --quiet --disable-pip-version-check "crocoddyl==3.2.0" \
	    "pin==3.9.0" "libpinocchio==3.9.0" "cmeel-urdfdom<5" "cmeel-tinyxml2<11" \
	  || { rm -rf $(CROC_VENV); exit 1; }
anchors: python $(CROC_PY)
	@rm -f $(DIR)/anchors.md
	@echo "bench: anchors (collocation multi-start, Crocoddyl, poe; $$(nproc) cores, not pinned)"
	@PYTHONPATH=$(abspath $(SOLVE_PY)) nice $(PYTHON) anchors/run.py --croc-python $(CROC_PY) \
	    $(if $(POE_OPT),,--json $(ROOT)/data/anchors.json) --out $(DIR)/anchors.md
	@if [ -s $(DIR)/anchors.md ] && [ -z "$(POE_OPT)" ]; then \
	    cd $(abspath $(ROOT)) && $(SECTION) "Anchors: reference optima" $(ABS_DIR)/anchors.md; fi

ifneq ($(MISSING),)
all: effort solve examples sweep overhead anchors optimal
harness check time count results profile:
	@echo "bench: skipped, missing: $(MISSING)."
	@echo "bench: install with: pip install pin cmeel-eigen cmeel-urdfdom-headers (and apt-get install cmake valgrind)"
else

all: results effort solve examples sweep overhead anchors optimal


$(HARNESS_DIR)/CMakeCache.txt: CMakeLists.txt | poe
	@mkdir -p $(HARNESS_DIR)
	@echo "bench: configuring the harness (cmake, Pinocchio from $(CMEEL))"
	@cmake -S . -B $(HARNESS_DIR) -DCMAKE_BUILD_TYPE=Release \
	    -DCMAKE_CXX_COMPILER="$(CXX)" -DCMAKE_CXX_FLAGS_RELEASE="$(BENCH_CXXFLAGS)" \
	    -DCMAKE_PREFIX_PATH="$(CMEEL)" -DPOE_ROOT="$(abspath $(ROOT))" \
	    -DPOE_LIB="$(abspath $(POE_LIB))" > $(HARNESS_DIR)/configure.log 2>&1 \
	  || { cat $(HARNESS_DIR)/configure.log; rm -f $@; exit 1; }

harness: poe $(HARNESS_DIR)/CMakeCache.txt
	@cmake --build $(HARNESS_DIR) > $(HARNESS_DIR)/build.log 2>&1 \
	  || { cat $(HARNESS_DIR)/build.log; exit 1; }
	@sh check_symbols.sh $(HARNESS)

check: harness
	@$(HARNESS) check

# make time prints a line per measurement; make (results) only the final table.
TIME_FLAGS := --verbose
results: TIME_FLAGS :=
results: ALGOS_FLAG :=
time: harness
	@echo "bench: timing ($(if $(TASKSET),$(TASKSET),not pinned: no taskset), $(BATCHES) batches of ~$(BATCH_MS) ms per library)"
	@$(TASKSET) $(HARNESS) time --batches $(BATCHES) --batch-ms $(BATCH_MS) $(TIME_FLAGS) $(ALGOS_FLAG) > $(TIME_TSV).tmp
	@mv $(TIME_TSV).tmp $(TIME_TSV)

count: harness
ifeq ($(VALGRIND),)
	@echo "bench: valgrind not found: no instruction counts"
	@rm -rf $(CG_DIR)
else
	@echo "bench: counting instructions (callgrind, $(CALLS) calls per function)"
	@rm -rf $(CG_DIR) && mkdir -p $(CG_DIR)
	@$(CG_ENV) valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=$(CG_DIR)/cg.out \
	    $(HARNESS) count --calls $(CALLS) $(ALGOS_FLAG) > $(CG_DIR)/stdout.tsv 2> $(CG_DIR)/valgrind.log \
	  || { cat $(CG_DIR)/valgrind.log; exit 1; }
endif

# poe's compile line, as the top-level Makefile has it.
POE_CC_LINE = $(shell $(MAKE) -s --no-print-directory -C $(ROOT) \
    --eval='bench-cc: ; @echo $$(CC) $$(CFLAGS_POE)' bench-cc $(POE_VARS))
results: time count
	@cd $(abspath $(ROOT)) && $(PYTHON) -m bench.report --time $(abspath $(TIME_TSV)) \
	    --callgrind $(abspath $(CG_DIR)) $(if $(POE_OPT),,--results $(RESULTS)) --poe-cc "$(POE_CC_LINE)" \
	    --harness-cxx "$(CXX) -std=c++17 $(BENCH_CXXFLAGS)" --calls $(CALLS) \
	    --taskset "$(TASKSET)"

# make profile MODEL=talos ALGO=crba LIB=poe: where the instructions of one call go.
MODEL ?= talos
ALGO  ?= crba
LIB   ?= poe
profile: harness
ifeq ($(VALGRIND),)
	@echo "bench: valgrind not found"
else
	@mkdir -p $(DIR)/profile
	@$(CG_ENV) valgrind --tool=callgrind --instr-atstart=no --dump-instr=yes \
	    --callgrind-out-file=$(DIR)/profile/$(MODEL)-$(ALGO)-$(LIB).out \
	    $(HARNESS) profile $(MODEL) $(ALGO) $(LIB) --calls $(CALLS) > /dev/null 2> $(DIR)/profile/valgrind.log \
	  || { cat $(DIR)/profile/valgrind.log; exit 1; }
	@callgrind_annotate --auto=yes --threshold=99 --context=1 \
	    --include=$(abspath $(ROOT)) $(DIR)/profile/$(MODEL)-$(ALGO)-$(LIB).out
	@echo "bench: $(CALLS) calls; profile in $(DIR)/profile/$(MODEL)-$(ALGO)-$(LIB).out"
endif

endif

clean:
	rm -rf $(OUT)
