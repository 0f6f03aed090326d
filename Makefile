# poe - build, test, benchmark, install.
#
#   make                 libpoe.a and libpoe.so in build/cc-double/ (build/cc-float/ with FLOAT=1)
#   make test            C tests, then the Python tests; ends "N passed, N failed"
#   make test-py         the Python tests only (bindings/python against Pinocchio)
#   make check           test in double and float, with gcc and clang, sanitize, fuzz
#                        (10 s a target), memcheck and test-py-asan (tests/check_all.sh)
#   make FLOAT=1 test    the same with poe_real = float
#   make CC=clang test   with clang
#   make sanitize        C tests under AddressSanitizer + UBSan (clang)
#   make fuzz            each fuzz target for FUZZ_SECONDS (default 10) s (tests/fuzz)
#   make memcheck        C tests under valgrind memcheck
#   make test-py-asan    the Python tests with the extension built with AddressSanitizer
#   make cross           the core for Cortex-M4F (float) and Cortex-M7 (double), and the
#                        servo loop firmware (examples/servo_loop.c) for the M4F
#   make servo-count     instructions per servo tick on the host (callgrind)
#   make servo-model     regenerate examples/servo/puma762.h and ur5.h (poe export-c)
#   make firmware-test   the servo loop firmware, RNEA and a B-spline on an emulated
#                        Cortex-M4F (QEMU), against the host's double build
#   make float-accuracy  the float build's errors against the double build (a table)
#   make bench           benchmarks (bench/RESULTS.md)
#   make demo            solve and draw the example problems into out/ (tools/demo.py)
#   make install PREFIX=/usr/local DESTDIR=
#
# MAX_JOINTS=N sets POE_MAX_JOINTS (default 64).

CC       ?= cc
FLOAT    ?= 0
OPT      ?= -O3
PREFIX   ?= /usr/local
DESTDIR  ?=
VERSION  := 0.1.0
WARN     := -std=c99 -Wall -Wextra -Wpedantic -Werror
CFLAGS_POE = $(WARN) $(OPT) $(EXTRA_CFLAGS)
CPPFLAGS_POE = -Iinclude $(CONFIG_DEFS)

ifeq ($(FLOAT),1)
CONFIG_DEFS += -DPOE_FLOAT
LIB_CFLAGS  += -Wdouble-promotion  # the library only: tests compute references in double
endif
# One build directory per compiler and precision, so that switching either
# never links stale objects.
BUILD    ?= build/$(notdir $(firstword $(CC)))-$(if $(filter 1,$(FLOAT)),float,double)
ifdef MAX_JOINTS
CONFIG_DEFS += -DPOE_MAX_JOINTS=$(MAX_JOINTS)
endif

# The optimizer (libpoe_opt, Ipopt) is a host tool, built in double only.
HAVE_IPOPT := $(if $(filter 1,$(FLOAT)),,$(shell pkg-config --exists ipopt 2>/dev/null && echo 1))
IPOPT_CFLAGS := $(if $(HAVE_IPOPT),$(shell pkg-config --cflags ipopt))
IPOPT_LIBS   := $(if $(HAVE_IPOPT),$(shell pkg-config --libs ipopt))

SRC   := $(wildcard libpoe/*.c)
HDR   := $(wildcard include/poe/*.h) libpoe/lie.h libpoe/internal.h
OBJ   := $(SRC:libpoe/%.c=$(BUILD)/obj/%.o)
PIC   := $(SRC:libpoe/%.c=$(BUILD)/pic/%.o)
CTESTS := $(patsubst tests/%.c,$(BUILD)/tests/%,$(wildcard tests/test_*.c))
OPT_SRC := $(wildcard libpoe/opt/*.c)
OPT_OBJ := $(OPT_SRC:libpoe/opt/%.c=$(BUILD)/opt/%.o)
OPT_LIBS := $(if $(HAVE_IPOPT),$(BUILD)/libpoe_opt.a $(BUILD)/libpoe_opt.so)
OPT_TESTS := $(if $(HAVE_IPOPT),$(patsubst tests/opt/%.c,$(BUILD)/tests/opt_%,$(wildcard tests/opt/test_*.c)))
# The fuzz targets (tests/fuzz) built as plain programs that replay the kept
# inputs: the corpus and the regressions of crashes found and fixed.
FUZZ_TARGETS := $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ_REPLAY := $(FUZZ_TARGETS:%=$(BUILD)/tests/fuzz_%)

.PHONY: all test test-c test-py check golden sanitize cross bench demo demo-run install clean \
        fuzz fuzz-build fuzz-merge memcheck memcheck-run test-py-asan servo-count servo-model \
        firmware-test float-accuracy
all: $(BUILD)/libpoe.a $(BUILD)/libpoe.so $(OPT_LIBS)

$(BUILD)/obj/%.o: libpoe/%.c $(HDR) | $(BUILD)/obj
	$(CC) $(CPPFLAGS_POE) $(CFLAGS_POE) $(LIB_CFLAGS) -c $< -o $@
$(BUILD)/pic/%.o: libpoe/%.c $(HDR) | $(BUILD)/pic
	$(CC) $(CPPFLAGS_POE) $(CFLAGS_POE) $(LIB_CFLAGS) -fPIC -c $< -o $@
$(BUILD)/libpoe.a: $(OBJ)
	rm -f $@ && ar rcs $@ $^
$(BUILD)/libpoe.so: $(PIC)
	$(CC) -shared -o $@ $^ -lm
$(BUILD)/obj $(BUILD)/pic $(BUILD)/tests $(BUILD)/opt $(BUILD)/glue:
	mkdir -p $@

$(BUILD)/opt/%.o: libpoe/opt/%.c $(HDR) include/poe/opt.h $(wildcard libpoe/opt/*.h) | $(BUILD)/opt
	$(CC) $(CPPFLAGS_POE) $(IPOPT_CFLAGS) $(CFLAGS_POE) -fPIC -c $< -o $@
$(BUILD)/libpoe_opt.a: $(OPT_OBJ)
	rm -f $@ && ar rcs $@ $^
$(BUILD)/libpoe_opt.so: $(OPT_OBJ) $(BUILD)/libpoe.so
	$(CC) -shared -o $@ $(OPT_OBJ) -L$(BUILD) -lpoe $(IPOPT_LIBS) -lm
$(BUILD)/tests/opt_%: tests/opt/%.c tests/check.h tests/models.h $(OPT_LIBS) $(BUILD)/libpoe.a | $(BUILD)/tests
	$(CC) $(CPPFLAGS_POE) -Itests $(IPOPT_CFLAGS) $(CFLAGS_POE) $< $(BUILD)/libpoe_opt.a \
	  $(BUILD)/libpoe.a $(IPOPT_LIBS) -lm -o $@

$(BUILD)/tests/%: tests/%.c tests/check.h tests/golden.h tests/models.h $(BUILD)/libpoe.a | $(BUILD)/tests
	$(CC) $(CPPFLAGS_POE) -Itests $(CFLAGS_POE) $< $(BUILD)/libpoe.a -lm -o $@

$(BUILD)/tests/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(BUILD)/libpoe.a | $(BUILD)/tests
	$(CC) $(CPPFLAGS_POE) $(CFLAGS_POE) -D_POSIX_C_SOURCE=200809L -DFUZZ_REPLAY \
	  -DFUZZ_NAME='"fuzz_$*"' -DFUZZ_DIRS='"tests/fuzz/corpus/$* tests/fuzz/regressions/$*"' \
	  $< $(BUILD)/libpoe.a -lm -o $@

# The glue of the Python package (bindings/python/glue) as C: compiled with
# the core's flags (and POE_LANES) and linked with it into the test program
# tests/python/test_glue.c; double only, as the package is.
GLUE_OBJ := $(patsubst bindings/python/glue/%.c,$(BUILD)/glue/%.o,$(wildcard bindings/python/glue/*.c))
GLUE_TEST := $(if $(filter 1,$(FLOAT)),,$(BUILD)/tests/python_glue)
$(BUILD)/glue/%.o: bindings/python/glue/%.c $(wildcard bindings/python/glue/*.h) $(HDR) \
                   libpoe/rnea_lanes.c | $(BUILD)/glue
	$(CC) $(CPPFLAGS_POE) -Ilibpoe $(CFLAGS_POE) -pthread -c $< -o $@
$(BUILD)/tests/python_glue: tests/python/test_glue.c tests/check.h tests/models.h $(GLUE_OBJ) \
                            $(BUILD)/libpoe.a | $(BUILD)/tests
	$(CC) $(CPPFLAGS_POE) -Itests -Ibindings/python/glue $(CFLAGS_POE) $< $(GLUE_OBJ) \
	  $(BUILD)/libpoe.a -pthread -lm -o $@

# The servo loop example closes the loop around a simulated arm and checks
# that it tracks (examples/servo_loop.c).
SERVO_HDR := examples/servo/puma762.h examples/servo/io.h examples/servo/plant.h \
             examples/servo/path.h
SERVO := $(BUILD)/examples/servo_loop
$(SERVO): $(SERVO_HDR)

# The C suite: the test programs, the Python glue's, the fuzz replays, the
# servo loop, the symbols the libraries export, and the checks of the cross,
# firmware and install builds.
C_PROGRAMS = $(CTESTS) $(OPT_TESTS) $(GLUE_TEST) $(FUZZ_REPLAY) $(SERVO)
C_SUITE = $(C_PROGRAMS) tests/check_exports.sh tests/check_cross.sh tests/check_servo_firmware.sh \
          tests/check_install.sh
test-c: $(C_PROGRAMS) $(BUILD)/libpoe.a $(BUILD)/libpoe.so
	@BUILD=$(BUILD) sh tests/run_tests.sh $(C_SUITE)

# make test: the C suite, then the Python tests, in one sum.
test: $(C_PROGRAMS) $(BUILD)/libpoe.a $(BUILD)/libpoe.so
	@$(PYTEST_ENV) sh tests/run_tests.sh $(C_SUITE) tests/python/run.sh

# The Python front end (bindings/python) built into $(BUILD)/python and tested
# by pytest against Pinocchio (tests/python/run.sh). It is double only and is
# compiled by the interpreter's compiler, so it runs once per `make check`: in
# the double build of cc/gcc. PYTEST=1 forces it, PYTEST=0 skips it.
PYTEST ?= $(if $(filter 1,$(FLOAT)),0,$(if $(filter cc gcc,$(notdir $(firstword $(CC)))),1,0))
PYTEST_WHY := $(if $(filter 1,$(FLOAT)),FLOAT=1: the Python package is double only,runs in the cc double build; PYTEST=1 forces it)
PYTEST_ENV = BUILD=$(BUILD) PYTEST=$(PYTEST) PYTEST_WHY="$(PYTEST_WHY)" MAX_JOINTS=$(MAX_JOINTS)
test-py: $(BUILD)/libpoe.a
	@$(PYTEST_ENV) sh tests/run_tests.sh tests/python/run.sh

check:
	@sh tests/check_all.sh

# The Python tests once more, with the extension (the core and the glue)
# built with AddressSanitizer by the interpreter's compiler (gcc), whose
# runtime LD_PRELOAD puts first (with libstdc++, so that it can intercept
# the C++ exceptions of other extensions, matplotlib's); leaks are not
# checked (the interpreter's own). In build/asan-py; its C test programs
# (test_export_c) compile the core from source, uninstrumented. The CasADi
# comparisons are left out (test_casadi.py, the tests marked casadi):
# CasADi loads its plugins with RTLD_DEEPBIND, which the sanitizer runtime
# cannot run; so are the tests marked slow (tests/python/pytest.ini), whose
# C code the others run too. setuptools keeps its objects in
# bindings/python/build and reuses them whatever the flags: the
# instrumented ones are removed before and after.
ASAN_PY_FLAGS := -g -fsanitize=address -fno-omit-frame-pointer
test-py-asan:
	@rm -rf bindings/python/build; \
	CFLAGS="$(ASAN_PY_FLAGS)" LDFLAGS="-fsanitize=address" BUILD=build/asan-py PYTEST=1 \
	  PYTEST_PRELOAD="$$($${PYCC:-gcc} -print-file-name=libasan.so) $$($${PYCC:-gcc} -print-file-name=libstdc++.so.6)" \
	  PYTEST_ARGS="--ignore=tests/python/test_casadi.py" PYTEST_ADDOPTS='-m "not slow and not casadi"' \
	  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 sh tests/run_tests.sh tests/python/run.sh; \
	rc=$$?; rm -rf bindings/python/build; exit $$rc

# Regenerate the golden data (needs Pinocchio, PyPI pin): the reference
# dynamics, then the optimized motions of the paper's examples. Commit the
# result with the reason in the commit message.
golden: $(BUILD)/libpoe.a
	@$(PYTEST_ENV) PYTEST=1 sh tests/python/run.sh --build-only
	python3 tools/make_golden.py
	PYTHONPATH=$(BUILD)/python python3 tools/make_golden_motions.py

# Sanitizers need their own objects: a separate build directory.
sanitize:
	$(MAKE) BUILD=build/sanitize CC=clang \
	  EXTRA_CFLAGS="-g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
	  test-c

# Fuzzing (tests/fuzz/README.md): libFuzzer targets for the builder and
# validation (and every algorithm on the model) and for B-splines and
# trajectories, built with clang, ASan and UBSan into build/fuzz(-float),
# and the URDF loader's harness (atheris, or a seeded mutation loop). Each
# runs FUZZ_SECONDS seconds from the corpus tests/fuzz/corpus/NAME (new
# inputs go to build/fuzz/corpus/NAME); a crash is saved as
# build/fuzz/crash-NAME-*. The summary ends "N passed, N failed".
# make fuzz-merge folds the new inputs into the committed corpus.
FUZZ_SECONDS ?= 10
FUZZ_BUILD := build/fuzz$(if $(filter 1,$(FLOAT)),-float)
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
fuzz: fuzz-build
	@$(PYTEST_ENV) BUILD=build/cc-double PYTEST=1 sh tests/python/run.sh --build-only
	@sh tests/fuzz/run.sh $(FUZZ_BUILD) build/cc-double/python $(FUZZ_SECONDS) $(FUZZ_TARGETS) urdf

fuzz-build:
	@$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD) CC=clang OPT=-O1 \
	  EXTRA_CFLAGS="-g -fsanitize=fuzzer-no-link $(FUZZ_SAN)" \
	  $(FUZZ_TARGETS:%=$(FUZZ_BUILD)/fuzz/fuzz_%)

$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(BUILD)/libpoe.a
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_POE) $(CFLAGS_POE) -fsanitize=fuzzer $< $(BUILD)/libpoe.a -lm -o $@

fuzz-merge: fuzz-build
	@sh tests/fuzz/run.sh --merge $(FUZZ_BUILD) build/cc-double/python 0 $(FUZZ_TARGETS) urdf

# Cross builds for Cortex-M (Debian's gcc-arm-none-eabi and
# libnewlib-arm-none-eabi): float on an M4F, double on an M7, where doubles
# are in hardware (on the M4 they are software, __aeabi_d*).
# -fno-math-errno lets sqrtf be the vsqrt instruction (-ffreestanding would
# make it a call). tests/check_cross.sh checks what the objects reference.
CROSS_CC ?= arm-none-eabi-gcc
CROSS_M4F := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
CROSS_M7  := -mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16
# The servo loop firmware and the emulator test's programs: one build.
FW_BUILD := build/cross-m4f-servo
FW_MAKE = $(MAKE) --no-print-directory BUILD=$(FW_BUILD) CC=$(CROSS_CC) FLOAT=1 MAX_JOINTS=6 \
  EXTRA_CFLAGS="$(CROSS_M4F) -fno-math-errno -ffunction-sections -fdata-sections"
cross:
	$(MAKE) BUILD=build/cross-m4f CC=$(CROSS_CC) FLOAT=1 \
	  EXTRA_CFLAGS="$(CROSS_M4F) -fno-math-errno" build/cross-m4f/libpoe.a
	$(MAKE) BUILD=build/cross-m7 CC=$(CROSS_CC) FLOAT=0 \
	  EXTRA_CFLAGS="$(CROSS_M7) -fno-math-errno" build/cross-m7/libpoe.a
	$(FW_MAKE) $(FW_BUILD)/servo_loop.elf

# The servo loop as Cortex-M4F firmware: its own start-up code and memory
# map (examples/servo/), newlib-nano's libc and libm, no heap; the map file
# servo_loop.map shows what was linked (tests/check_servo_firmware.sh).
FW_LINK = $(CC) $(EXTRA_CFLAGS) -nostartfiles --specs=nano.specs -T examples/servo/m4f.ld \
  -Wl,--gc-sections -Wl,-Map=$(@:.elf=.map)
$(BUILD)/servo_loop.o: examples/servo_loop.c $(SERVO_HDR) $(HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_POE) $(CFLAGS_POE) -Wdouble-promotion -DSERVO_FIRMWARE -c $< -o $@
$(BUILD)/startup_m4f.o: examples/servo/startup_m4f.c
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -Wall -Wextra -Werror $(OPT) $(EXTRA_CFLAGS) -c $< -o $@
$(BUILD)/servo_loop.elf: $(BUILD)/startup_m4f.o $(BUILD)/servo_loop.o $(BUILD)/libpoe.a \
                         examples/servo/m4f.ld
	$(FW_LINK) $(BUILD)/startup_m4f.o $(BUILD)/servo_loop.o $(BUILD)/libpoe.a -lm -o $@

# make firmware-test: the servo loop firmware booted on an emulated
# Cortex-M4F (QEMU), ticking against the arm simulated on the target
# (tests/firmware/servo_plant.c in place of its idle loop), and the UR5's
# RNEA and the B-spline evaluation alone; their logs checked against the
# host's double build, instructions per call, flash and RAM
# (tests/firmware/run.sh, docs/testing.md).
FW_HOST := build/$(notdir $(firstword $(CC)))-double
FW_ELFS := $(addprefix $(FW_BUILD)/fw/,servo.elf rnea_ur5.elf spline.elf empty.elf)
firmware-test:
	@$(MAKE) -s --no-print-directory BUILD=$(FW_HOST) FLOAT=0 \
	  $(FW_HOST)/examples/servo_loop $(FW_HOST)/tests/firmware_check
	@$(FW_MAKE) -s $(FW_BUILD)/servo_loop.elf $(FW_ELFS)
	@sh tests/firmware/run.sh $(FW_HOST) $(FW_BUILD)
$(BUILD)/fw/%.o: tests/firmware/%.c tests/firmware/harness.h $(SERVO_HDR) examples/servo/ur5.h $(HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_POE) -Iexamples $(CFLAGS_POE) -Wdouble-promotion -c $< -o $@
FW_TEST_LINK = $(FW_LINK) --specs=rdimon.specs -Wl,--defsym,end=_ebss
$(BUILD)/fw/servo.elf: $(BUILD)/startup_m4f.o $(BUILD)/servo_loop.o $(BUILD)/fw/servo_plant.o \
                       $(BUILD)/fw/harness.o $(BUILD)/libpoe.a examples/servo/m4f.ld
	$(FW_TEST_LINK) $(filter %.o %.a,$^) -lm -o $@
$(BUILD)/fw/%.elf: $(BUILD)/startup_m4f.o $(BUILD)/fw/%.o $(BUILD)/fw/harness.o \
                   $(BUILD)/libpoe.a examples/servo/m4f.ld
	$(FW_TEST_LINK) $(filter %.o %.a,$^) -lm -o $@
$(BUILD)/tests/firmware_check: tests/firmware/check.c tests/check.h $(SERVO_HDR) \
                               examples/servo/ur5.h $(BUILD)/libpoe.a | $(BUILD)/tests
	$(CC) $(CPPFLAGS_POE) -Itests -Iexamples $(CFLAGS_POE) $< $(BUILD)/libpoe.a -lm -o $@

# make float-accuracy: the float build's error against the double build for
# RNEA, its derivatives, CRBA and ABA on the bench's models and the tests',
# and for the servo loop's B-spline: bench/float_accuracy.c built in both,
# compared by bench/float_accuracy.py (needs Pinocchio); the table goes to
# build/float-accuracy/table.md (docs/testing.md has it).
FA_BUILD := build/float-accuracy
float-accuracy:
	@$(MAKE) -s --no-print-directory BUILD=$(FA_BUILD)/double FLOAT=0 $(FA_BUILD)/double/float_accuracy
	@$(MAKE) -s --no-print-directory BUILD=$(FA_BUILD)/float FLOAT=1 $(FA_BUILD)/float/float_accuracy
	python3 -m bench.float_accuracy $(FA_BUILD)/double/float_accuracy \
	  $(FA_BUILD)/float/float_accuracy $(FA_BUILD)
$(BUILD)/float_accuracy: bench/float_accuracy.c tests/golden.h examples/servo/path.h $(BUILD)/libpoe.a
	$(CC) $(CPPFLAGS_POE) -Itests -Iexamples $(CFLAGS_POE) $< $(BUILD)/libpoe.a -lm -o $@

# Valgrind memcheck over the C test programs, built with -g in their own
# directory (tests/memcheck.sh; suppressions in tests/memcheck.supp).
memcheck:
	@$(MAKE) --no-print-directory BUILD=build/memcheck EXTRA_CFLAGS=-g memcheck-run
memcheck-run: $(C_PROGRAMS)
	@sh tests/memcheck.sh $(C_PROGRAMS)

servo-count: $(SERVO)
	@sh tools/servo_count.sh $(BUILD)

# The firmware's models (needs the Python package): the servo's, from the
# paper's Puma 762, and the UR5 of example-robot-data (the emulator test's
# RNEA alone), named by its path under example-robot-data's robots folder.
servo-model: $(BUILD)/libpoe.a
	@$(PYTEST_ENV) PYTEST=1 sh tests/python/run.sh --build-only
	PYTHONPATH=$(BUILD)/python python3 -m poe export-c data/models/puma762.urdf --name puma762 \
	  -o examples/servo/puma762.h
	cd "$$(python3 -m cmeel cmake)/share/example-robot-data/robots" && \
	  PYTHONPATH=$(abspath $(BUILD)/python) python3 -m poe export-c \
	  ur_description/urdf/ur5_robot.urdf --name ur5 -o $(CURDIR)/examples/servo/ur5.h

# make demo: checks what it needs (tools/demo.py --check) and, if something is
# missing, runs tools/setup.sh (as root; otherwise says so and stops); then,
# in a fresh make (which sees Ipopt if setup just installed it), builds the
# core, runs examples/dynamics_tour, builds the Python package into
# $(BUILD)/python, and runs tools/demo.py: the example problems solved and
# drawn into out/ (videos, strips, plots, out/results.md).
# DEMO_OUT is the output folder; DEMO_ARGS passes options to tools/demo.py,
# e.g. DEMO_ARGS="--max-iter 20 weightlifter" (--quick: the smoke test's size).
DEMO_OUT ?= out
DEMO_ARGS ?=
demo:
	@python3 tools/demo.py --check >/dev/null 2>&1 || { \
	  python3 tools/demo.py --check; \
	  if [ "$$(id -u)" = 0 ]; then echo "make demo: installing what is missing (tools/setup.sh)"; \
	    sh tools/setup.sh && python3 tools/demo.py --check; \
	  else echo "make demo: run tools/setup.sh as root first"; exit 1; fi; }
	@$(MAKE) --no-print-directory demo-run

demo-run: $(BUILD)/examples/dynamics_tour
	@echo "== examples/dynamics_tour (the C API)"
	@$(BUILD)/examples/dynamics_tour
	@echo "== building the Python package into $(BUILD)/python"
	@$(PYTEST_ENV) PYTEST=1 sh tests/python/run.sh --build-only
	@echo "== solving and drawing the example problems into $(DEMO_OUT)/"
	@PYTHONPATH=$(BUILD)/python python3 tools/demo.py --out $(DEMO_OUT) $(DEMO_ARGS)

$(BUILD)/examples/%: examples/%.c $(BUILD)/libpoe.a
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_POE) $(CFLAGS_POE) $< $(BUILD)/libpoe.a -lm -o $@

bench:
	@$(MAKE) -s -C bench

install: all
	mkdir -p $(DESTDIR)$(PREFIX)/include/poe $(DESTDIR)$(PREFIX)/lib/pkgconfig
	cp include/poe/*.h $(DESTDIR)$(PREFIX)/include/poe/
	cp $(BUILD)/libpoe.a $(BUILD)/libpoe.so $(OPT_LIBS) $(DESTDIR)$(PREFIX)/lib/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' \
	    -e 's|@CFLAGS@|$(CONFIG_DEFS)|' poe.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/poe.pc

clean:
	rm -rf build out
