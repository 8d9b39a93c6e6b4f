# mcpm -- one plain Makefile (GNU make).  See README.md.
#
#   make                 (make all) build/mcpm, the tests and the tools
#   make mcpm            build/mcpm alone (all cores via pthreads)
#   make tests           the test binaries build/test_* and the fuzz targets' plain forms
#   make tools           the tools: build/compare, build/rmse, ... (tools/README.md)
#   make THREADS=0       single-threaded build: no pthreads at all
#   make REAL=double     `real` is double instead of float
#   make PLATFORM=iso    ISO C99 only: no POSIX call or header in the library
#                        (src/sys.c, src/io.c fallbacks), THREADS=0 by default
#   make SAN=1           ASan + UBSan (float casts included)
#   make CC=clang        any C99 compiler
#   make test            build and run every test; ends "N passed, N failed"
#   make run             render scenes/cornell.scene to cornell.png
#   make bench           ray throughput, stage seconds 1 vs 2 threads, accuracy vs time;
#                        figures to build/bench.txt (build/bench_compare A B: ratios);
#                        BENCH_QUICK=1: about a minute
#   make onefile         build/mcpm-onefile.c, the whole program in one file
#   make clean           remove build/ (BUILD=...: that folder) and cornell.png
#   make mutants         the tests must fail for every patch in tests/mutants/
#   make fuzz SECONDS=N  fuzz the scene/OBJ/MTL readers (not part of test);
#                        FUZZ_TARGET=scene: parse and render instead
#   make crosscheck      mcpm against Blender's Cycles (installs blender if missing;
#                        CROSSCHECK_QUICK=1: the short version CI runs)
#   make results         docs/results.md: Fig. 3 plots, time-to-target, pictures
#                        (tens of minutes; RESULTS_QUICK=1: a few)
#   make cluster-check   a split render on a real one-node Slurm cluster started
#                        here (root; apt-get install slurm-wlm munge; ~1 min)
#   make target-full     --target-error's test at 256x256 (minutes)
#   make balance-sweep   --balance auto against the fixed balances (90 min; SWEEP_*)
#   make noise-split     where the hybrid's noise lives (docs/results.md; NOISE_*)
#   make ray-cost        what a counted ray costs in time, per pass (RAYCOST_*; 2 min)
#   make embree-bench    mcpm's BVH against Embree in one process (needs
#                        libembree-dev; not part of all or test; a few minutes)
#
# Changing any of CC, THREADS, REAL, SAN or OPT rebuilds everything (the
# flags are stamped into build/flags.*).

CC      ?= cc
PLATFORM ?= posix
ifeq ($(PLATFORM),iso)
THREADS ?= 0
endif
THREADS ?= 1
REAL    ?= float
SAN     ?= 0
OPT     ?= -O2
BUILD   ?= build
SECONDS ?= 10
RUNS    ?= 3
SIZE    ?= 128x128

WARN = -std=c99 -pedantic -Wall -Wextra -Werror -Wdouble-promotion -Wshadow \
       -Wstrict-prototypes -Wmissing-prototypes -Wpointer-arith -Wundef \
       -Wwrite-strings -Wvla
# _FILE_OFFSET_BITS=64: 32-bit glibc targets under a 64-bit kernel need it for
# readdir/stat (docs/porting.md); a no-op on 64-bit hosts.
DEFS = -D_POSIX_C_SOURCE=200809L -D_FILE_OFFSET_BITS=64
# PLATFORM=iso: the library and mcpm see ISO C99 alone; the tests still use
# POSIX (fork, pipes, directories) to drive it and the tools' benchmarks time
# themselves with clock_gettime, so those two keep the feature macros.
ifeq ($(PLATFORM),iso)
TEST_DEFS := $(DEFS)
DEFS = -DMCPM_ISO
endif
LIBS = -lm
ifeq ($(THREADS),0)
DEFS += -DMCPM_NO_THREADS
else
LIBS += -pthread
endif
ifeq ($(REAL),double)
DEFS += -DMCPM_REAL_DOUBLE
endif
ifeq ($(SAN),1)
OPT  = -O1 -g -fno-omit-frame-pointer
SANF = -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
endif

# tcc cannot write dependency files; every other compiler gets -MMD -MP.
DEPF = $(if $(findstring tcc,$(CC)),,-MMD -MP)
CFLAGS_ALL = $(WARN) $(OPT) -ffp-contract=off $(DEFS) $(SANF) $(CFLAGS)
LDFLAGS_ALL = $(SANF) $(LDFLAGS)

# The program's top layer (main.c, and cli.c: argv into options) prints and
# exits; the library below it never does.
CLI_SRC  = src/main.c src/cli.c
LIB_SRC  = $(filter-out $(CLI_SRC),$(wildcard src/*.c))
LIB_OBJ  = $(LIB_SRC:src/%.c=$(BUILD)/obj/%.o)
# tests/ by kind, one folder each (docs/design.md, "Tests"): unit, oracle
# (statistical and analytic oracles), cli (the command line and the file
# system), tools, house (the house rules); build/test_NAME, whatever its
# folder, run in the order of their names.
TEST_SRC = $(wildcard tests/*/test_*.c)
TEST_NAMES = $(sort $(notdir $(TEST_SRC:.c=)))
TEST_BIN = $(TEST_NAMES:%=$(BUILD)/%)
# tools/README.md: the tools by audience, one folder each; every C tool is
# one file there and builds to build/NAME, whatever its folder.
TOOL_DIRS = user results bench gen
TOOL_SRC = $(foreach d,$(TOOL_DIRS),$(wildcard tools/$(d)/*.c))
TOOL_NAMES = $(notdir $(TOOL_SRC:.c=))
TOOL_BIN = $(TOOL_NAMES:%=$(BUILD)/%)

STAMP := $(BUILD)/flags.$(shell printf '%s' '$(CC) $(CFLAGS_ALL) $(LDFLAGS_ALL) $(LIBS)' | cksum | cut -d' ' -f1)

.PHONY: all mcpm tests tools test run bench onefile clean fuzz mutants cluster-check
# Keep the objects of tests and tools (pattern-chain intermediates), so a
# second `make` has nothing to do.  They are named one by one: an empty
# `.SECONDARY:` would make the flags stamp secondary too, and a missing
# secondary file is never remade, so a changed switch would rebuild nothing
# (tests/house/test_make.c).
.SECONDARY: $(TEST_NAMES:%=$(BUILD)/obj/tests/%.o) $(TOOL_NAMES:%=$(BUILD)/obj/tools/%.o) $(BUILD)/obj/tools/tool.o \
            $(BUILD)/obj/tools/raybench_rays.o \
            $(patsubst tests/%.c,$(BUILD)/obj/%.o,$(wildcard tests/fuzz_*.c))
all: mcpm tests tools
mcpm: $(BUILD)/mcpm
tests: $(TEST_BIN) $(BUILD)/fuzz_scene $(BUILD)/fuzz_reader
tools: $(TOOL_BIN)

$(STAMP):
	@mkdir -p $(BUILD)/obj
	@rm -f $(BUILD)/flags.*
	@touch $@

$(BUILD)/obj/%.o: src/%.c $(STAMP)
	$(CC) $(CFLAGS_ALL) $(DEPF) -c $< -o $@

# A test's object is obj/tests/NAME.o, whatever its folder (one pattern rule
# per folder; a dependency file never names a path a test has left).
TEST_CC = $(CC) $(CFLAGS_ALL) $(TEST_DEFS) -Isrc -Itests -Itools $(DEPF) -c $< -o $@
$(BUILD)/obj/tests/%.o: tests/unit/%.c $(STAMP) | $(BUILD)/obj/tests
	$(TEST_CC)
$(BUILD)/obj/tests/%.o: tests/oracle/%.c $(STAMP) | $(BUILD)/obj/tests
	$(TEST_CC)
$(BUILD)/obj/tests/%.o: tests/cli/%.c $(STAMP) | $(BUILD)/obj/tests
	$(TEST_CC)
$(BUILD)/obj/tests/%.o: tests/tools/%.c $(STAMP) | $(BUILD)/obj/tests
	$(TEST_CC)
$(BUILD)/obj/tests/%.o: tests/house/%.c $(STAMP) | $(BUILD)/obj/tests
	$(TEST_CC)
$(BUILD)/obj/tests:
	mkdir -p $@

# A tool's object is obj/tools/NAME.o, whatever its folder (one pattern rule
# per folder; a dependency file never names a path a tool has left).
TOOL_CC = $(CC) $(CFLAGS_ALL) $(TEST_DEFS) -Isrc -Itools $(DEPF) -c $< -o $@
$(BUILD)/obj/tools/%.o: tools/user/%.c $(STAMP) | $(BUILD)/obj/tools
	$(TOOL_CC)
$(BUILD)/obj/tools/%.o: tools/results/%.c $(STAMP) | $(BUILD)/obj/tools
	$(TOOL_CC)
$(BUILD)/obj/tools/%.o: tools/bench/%.c $(STAMP) | $(BUILD)/obj/tools
	$(TOOL_CC)
$(BUILD)/obj/tools/%.o: tools/gen/%.c $(STAMP) | $(BUILD)/obj/tools
	$(TOOL_CC)
$(BUILD)/obj/tools/tool.o: tools/tool.c $(STAMP) | $(BUILD)/obj/tools
	$(TOOL_CC)
# A tool in more than one file keeps its other parts in a folder of its name.
$(BUILD)/obj/tools/raybench_%.o: tools/bench/raybench/%.c $(STAMP) | $(BUILD)/obj/tools
	$(TOOL_CC)
$(BUILD)/raybench: $(BUILD)/obj/tools/raybench.o $(BUILD)/obj/tools/raybench_rays.o \
		$(BUILD)/obj/tools/tool.o $(BUILD)/libmcpm.a
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS)
$(BUILD)/obj/tools:
	mkdir -p $@

$(BUILD)/libmcpm.a: $(LIB_OBJ)
	rm -f $@
	ar rcs $@ $(LIB_OBJ)

$(BUILD)/mcpm: $(BUILD)/obj/main.o $(BUILD)/obj/cli.o $(BUILD)/libmcpm.a
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS)

$(BUILD)/test_%: $(BUILD)/obj/tests/test_%.o $(BUILD)/libmcpm.a
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS)

$(BUILD)/%: $(BUILD)/obj/tools/%.o $(BUILD)/obj/tools/tool.o $(BUILD)/libmcpm.a
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS)

# The fuzz targets' plain-main forms (tests/cli/test_bad.c runs them over
# scenes/ and tests/bad/); `make fuzz` builds the libFuzzer/AFL++ forms.
$(BUILD)/obj/fuzz_%.o: tests/fuzz_%.c $(STAMP)
	$(CC) $(CFLAGS_ALL) $(TEST_DEFS) -Isrc $(DEPF) -c $< -o $@

$(BUILD)/fuzz_scene $(BUILD)/fuzz_reader: $(BUILD)/fuzz_%: $(BUILD)/obj/fuzz_%.o \
		$(BUILD)/obj/fuzz_common.o $(BUILD)/libmcpm.a
	$(CC) $(LDFLAGS_ALL) -o $@ $^ $(LIBS)

# The tests find the binary, the scenes and a scratch folder through these.
test: all
	@mkdir -p $(BUILD)/tmp
	@MCPM_BIN=$(BUILD)/mcpm MCPM_TMP=$(BUILD)/tmp sh tests/run.sh $(TEST_BIN)

# Not part of `make test`: fuzz tests/fuzz_reader.c (FUZZ_TARGET=scene:
# tests/fuzz_scene.c) for SECONDS seconds (libFuzzer, else AFL++;
# docs/verification.md "Hostile input").
FUZZ_TARGET ?= reader
fuzz:
	MAKE="$(MAKE)" FUZZ_TARGET=$(FUZZ_TARGET) sh tests/fuzz/run.sh $(BUILD) $(SECONDS)

# Not part of test: starts munged, slurmctld and slurmd (tools/cluster/check.sh).
cluster-check: $(BUILD)/mcpm $(BUILD)/merge
	sh tools/cluster/check.sh

run: $(BUILD)/mcpm
	$(BUILD)/mcpm -o cornell.png scenes/cornell.scene

bench: all
	SECONDS=$(SECONDS) RUNS=$(RUNS) SIZE=$(SIZE) sh tools/bench/bench.sh $(BUILD) $(OBJ)

# Each deliberate estimator error of tests/mutants/ must fail the tests
# (tools/ports/mutants.sh, docs/verification.md); minutes on two cores.
mutants:
	sh tools/ports/mutants.sh $(BUILD)

# mcpm pt and hybrid against Cycles on named regions, and Cycles against a
# closed form (tools/ports/crosscheck.sh, docs/verification.md); 10-20 minutes,
# CROSSCHECK_QUICK=1 under 2 minutes.
.PHONY: crosscheck
crosscheck: all
	sh tools/ports/crosscheck.sh $(BUILD)

# docs/results.md and docs/results/ (tools/results/results.sh): the paper's Fig. 3,
# time-to-target and equal-time tables, pictures, the balance sweep, against
# the references in scenes/ref/ (RESULTS_REFS=rebuild makes them again);
# about 40 minutes, RESULTS_QUICK=1 about 5.  Not part of `make test`.
.PHONY: results
results: all
	sh tools/results/results.sh $(BUILD)

# --target-error at full size: tests/oracle/test_target.c at 256x256 against the
# references, up to 64 iterations (make test runs it at 64x64); minutes.
.PHONY: target-full
target-full: all
	@mkdir -p $(BUILD)/tmp
	MCPM_TARGET_FULL=1 MCPM_BIN=$(BUILD)/mcpm MCPM_TMP=$(BUILD)/tmp $(BUILD)/test_target

# Where the hybrid's noise lives, per class of pixels, and what a lever on
# one class could give at most (tools/results/noise_split.sh; ~8 min).
.PHONY: noise-split
noise-split: all
	sh tools/results/noise_split.sh $(BUILD)

# The seconds per counted ray of the PT and the photon pass, which
# --balance auto prices alike (tools/results/ray_cost.sh).
.PHONY: ray-cost
ray-cost: all
	sh tools/results/ray_cost.sh $(BUILD)

# --balance auto against the fixed balances (tools/results/balance_sweep.sh; the
# full measurement is 90 minutes of both cores: SWEEP_* make it smaller).
.PHONY: balance-sweep
balance-sweep: all
	sh tools/results/balance_sweep.sh $(BUILD)

# build/embree_pair (tools/bench/embree/, docs/performance.md "Ray traversal: the
# BVH against Embree"): built and run only here, and only where Debian's
# libembree-dev is installed; nothing else depends on it.
# EMBREE_ARGS="--pairs 11" passes options through.
EMBREE_H    ?= /usr/include/embree3/rtcore.h
EMBREE_ARGS ?=
EMBREE_SRC   = $(addprefix tools/bench/embree/,embree_pair.c agree.c mesh.c rays.c)
.PHONY: embree-bench
embree-bench:
	@if [ ! -f $(EMBREE_H) ]; then \
	    echo "embree-bench: $(EMBREE_H) not found; install Embree 3 first: apt-get install libembree-dev"; \
	    exit 1; fi
	@$(MAKE) --no-print-directory $(BUILD)/embree_pair
	nice $(BUILD)/embree_pair $(EMBREE_ARGS) cornell spheres

$(BUILD)/embree_pair: $(EMBREE_SRC) $(wildcard tools/bench/embree/*.h) $(BUILD)/libmcpm.a
	$(CC) $(CFLAGS_ALL) $(TEST_DEFS) -Isrc -Itools/bench/embree -o $@ $(EMBREE_SRC) $(BUILD)/libmcpm.a $(LDFLAGS_ALL) \
	    -lembree3 $(LIBS)

onefile:
	@mkdir -p $(BUILD)
	sh tools/ports/onefile.sh > $(BUILD)/mcpm-onefile.c
	$(CC) $(CFLAGS_ALL) -o $(BUILD)/mcpm-onefile $(BUILD)/mcpm-onefile.c $(LIBS)

clean:
	rm -rf $(BUILD) cornell.png

-include $(wildcard $(BUILD)/obj/*.d $(BUILD)/obj/*/*.d)
