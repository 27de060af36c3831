# GEO station-keeping flight software: the one entry point.
#   make            bootstrap, then build the fsw library, the unit tests and gss-design
#   make test       build and run every test suite; ends with "N passed, N failed"
#   make design     print the paper's design and bounds (gss-design with defaults)
#   make report-bounds  bounds table and projection plots in build/report/bounds/
#   make report-bounds-grid  tightness of every method over a grid of configurations
#   make audit          adversarial audit of the onboard guarantee (gss-node --pipe)
#   make mutation       each guarantee fix undone in a copy: its tests must fail
#   make bench      instructions per flight-path call (callgrind), bound tightness, SIL throughput
#   make sil        the SIL run of the paper's scenario with its report (SCENARIO=, DAYS=, OUT=)
#   make lyapunov   statistical Lyapunov synthesis (seed 002): Condor-E and the GEO loop, every
#                   method, report in build/report/lyapunov/
#   make clean      remove build/ (keeps build/third_party and .venv)
# UNITY_DIR=/path/to/Unity uses your own Unity checkout instead of the fetched one.

SHELL := /bin/bash
.DEFAULT_GOAL := all
# Keep intermediate objects of the pattern-rule chains (cross-test), so make test does not rebuild them.
.SECONDARY:

BUILD := build
VENV := .venv
PY := $(VENV)/bin/python
UNITY_DEFAULT := $(BUILD)/third_party/cJSON-1.7.15/tests/unity
UNITY_DIR ?= $(UNITY_DEFAULT)
export UNITY_DIR

CC ?= gcc
ifeq ($(origin CC),default)
CC := gcc
endif

# The project's warning set (docs/design.md 3): fsw/, the tools and the tests all build with it.
WARN := -std=c99 -pedantic -Wall -Wextra -Werror -Wconversion -Wdouble-promotion \
        -Wshadow -Wcast-align -Wstrict-prototypes
# fsw/ is freestanding (no libc, no libm: builtins for sqrt/fabs) so it cross-compiles
# unchanged; -fno-math-errno lets sqrt become the FPU instruction.
FSW_FLAGS := $(WARN) -O2 -g -ffreestanding -fno-math-errno -ffunction-sections -fdata-sections \
             -Ifsw/include
HOST_FLAGS := $(WARN) -O2 -g -Ifsw/include
# Unity is third-party code: its own flags, not our -Werror set. Double support is on
# (cJSON's copy also turns it on in examples/unity_config.h).
UNITY_FLAGS := -std=c99 -O1 -g -DUNITY_INCLUDE_DOUBLE= -DUNITY_DOUBLE_PRECISION=1e-12 -w
TEST_FLAGS := $(WARN) -O1 -g -Ifsw/include -Itests/unit -I$(UNITY_DIR)/src \
              -DUNITY_INCLUDE_DOUBLE= -DUNITY_DOUBLE_PRECISION=1e-12

BOOTSTRAP_STAMP := $(BUILD)/.bootstrap.stamp

FSW_SRC := $(wildcard fsw/src/*.c)
FSW_OBJ := $(patsubst fsw/src/%.c,$(BUILD)/obj/fsw/%.o,$(FSW_SRC))
FSW_LIB := $(BUILD)/lib/libgssfsw.a
FSW_HDR := $(wildcard fsw/include/*.h)

TEST_SRC := $(wildcard tests/unit/test_*.c)
TEST_BIN := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TEST_HDR := $(wildcard tests/unit/*.h)
UNITY_OBJ := $(BUILD)/obj/unity/unity.o

GSS_DESIGN := $(BUILD)/bin/gss-design
GSS_NODE := $(BUILD)/bin/gss-node

# LCM from the pinned PyPI package: lcm-gen, liblcm and headers live in site-packages.
LCM_SP := $(VENV)/lib/python3.11/site-packages
LCM_GEN := $(LCM_SP)/bin/lcm-gen
LCM_TYPES := $(wildcard sil/lcm/*.lcm)
LCMGEN_DIR := $(BUILD)/lcmgen
LCMGEN_STAMP := $(LCMGEN_DIR)/.stamp
LCMGEN_C := $(patsubst sil/lcm/%.lcm,$(LCMGEN_DIR)/c/gss/gss_%.c,$(LCM_TYPES))

.PHONY: all bootstrap lib tests tools sil-build sil cross cross-test lint misra-report test check-symbols design bench report-bounds report-bounds-grid audit mutation lyapunov test-sanitize fuzz valgrind clean distclean

all: $(BOOTSTRAP_STAMP) lib tests tools sil-build

bootstrap: $(BOOTSTRAP_STAMP)
$(BOOTSTRAP_STAMP): tools/bootstrap.sh requirements.txt
	tools/bootstrap.sh
	@mkdir -p $(@D) && touch $@

lib: $(FSW_LIB)
tests: $(TEST_BIN)
tools: $(GSS_DESIGN)

$(BUILD)/obj/fsw/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(FSW_FLAGS) -c $< -o $@

$(FSW_LIB): $(FSW_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	ar rcs $@ $^

CLI_SRC := tools/cli/gss_cli.c
CLI_HDR := tools/cli/gss_cli.h

$(GSS_DESIGN): tools/gss_design/gss_design.c tools/gss_design/reference_bounds.c tools/gss_design/reference_bounds.h $(CLI_SRC) $(CLI_HDR) $(FSW_LIB) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) -Itools/gss_design -Itools/cli tools/gss_design/gss_design.c tools/gss_design/reference_bounds.c $(CLI_SRC) $(FSW_LIB) -lm -o $@

$(UNITY_OBJ): $(BOOTSTRAP_STAMP)
	@mkdir -p $(@D)
	$(CC) $(UNITY_FLAGS) -c $(UNITY_DIR)/src/unity.c -o $@

$(BUILD)/tests/%: tests/unit/%.c $(UNITY_OBJ) $(FSW_LIB) $(TEST_HDR) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(TEST_FLAGS) $< $(UNITY_OBJ) $(FSW_LIB) -lm -o $@

# LCM bindings (C for the node, Python for the plant), generated at build time.
$(LCMGEN_STAMP): $(LCM_TYPES) $(BOOTSTRAP_STAMP)
	rm -rf $(LCMGEN_DIR) && mkdir -p $(LCMGEN_DIR)/c/gss $(LCMGEN_DIR)/python
	$(LCM_GEN) -c --c-cpath $(LCMGEN_DIR)/c/gss --c-hpath $(LCMGEN_DIR)/c/gss --cinclude gss $(LCM_TYPES)
	$(LCM_GEN) -p --ppath $(LCMGEN_DIR)/python $(LCM_TYPES)
	touch $@

# The flight node: the only program that links liblcm. LCM's headers and the generated code
# are third-party / generated: -isystem and their own flags, not our -Werror set.
LCMGEN_OBJ := $(BUILD)/obj/lcmgen/lcmgen.o
$(LCMGEN_OBJ): $(LCMGEN_STAMP)
	@mkdir -p $(@D)
	cat $(LCMGEN_DIR)/c/gss/*.c > $(BUILD)/obj/lcmgen/all_types.c
	$(CC) -std=c99 -O2 -g -w -I$(LCMGEN_DIR)/c -isystem $(LCM_SP)/include -c $(BUILD)/obj/lcmgen/all_types.c -o $@

NODE_SRC := sil/node/gss_node.c sil/node/node_core.c
$(GSS_NODE): $(NODE_SRC) sil/node/node_core.h $(CLI_SRC) $(CLI_HDR) $(FSW_LIB) $(FSW_HDR) $(LCMGEN_OBJ)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) -D_POSIX_C_SOURCE=200809L -Itools/cli -isystem $(LCMGEN_DIR)/c -isystem $(LCM_SP)/include \
	    $(NODE_SRC) $(CLI_SRC) $(LCMGEN_OBJ) $(FSW_LIB) \
	    -L$(LCM_SP)/lib -Wl,-rpath,$(abspath $(LCM_SP)/lib) -llcm -lm -o $@

sil-build: $(GSS_NODE) $(LCMGEN_STAMP)

# ---- onboard targets (cross builds of fsw/, resource report) ----
CROSS_TARGETS := cortex-m7 rv32 ppc750
CROSS_PREFIX_cortex-m7 := arm-none-eabi-
CROSS_FLAGS_cortex-m7 := -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb
CROSS_PREFIX_rv32 := riscv64-unknown-elf-
CROSS_FLAGS_rv32 := -march=rv32imafdc -mabi=ilp32d
CROSS_PREFIX_ppc750 := powerpc-linux-gnu-
CROSS_FLAGS_ppc750 := -mcpu=750
# The project's warning set and -Werror; freestanding, sections per function for the linker
# and the report; -fstack-usage and -fcallgraph-info give the static stack analysis.
CROSS_COMMON := $(WARN) -O2 -ffreestanding -fno-math-errno -ffunction-sections -fdata-sections \
                -fstack-usage -fcallgraph-info=su -Ifsw/include

define CROSS_RULES
$(BUILD)/cross/$(1)/obj/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $$(@D)
	$(CROSS_PREFIX_$(1))gcc $(CROSS_COMMON) $(CROSS_FLAGS_$(1)) -c $$< -o $$@
$(BUILD)/cross/$(1)/libgssfsw.a: $(patsubst fsw/src/%.c,$(BUILD)/cross/$(1)/obj/%.o,$(FSW_SRC))
	rm -f $$@
	$(CROSS_PREFIX_$(1))ar rcs $$@ $$^
endef
$(foreach t,$(CROSS_TARGETS),$(eval $(call CROSS_RULES,$(t))))

cross: $(BOOTSTRAP_STAMP) $(foreach t,$(CROSS_TARGETS),$(BUILD)/cross/$(t)/libgssfsw.a)
	$(PY) tools/cross_report.py --build $(BUILD)/cross $(foreach t,$(CROSS_TARGETS),--target $(t)=$(CROSS_PREFIX_$(t)))

# Unit tests on Linux-hosted 32-bit targets under qemu-user (static binaries).
XTEST_TARGETS := armhf ppc
XTEST_PREFIX_armhf := arm-linux-gnueabihf-
XTEST_QEMU_armhf := qemu-arm
XTEST_PREFIX_ppc := powerpc-linux-gnu-
XTEST_QEMU_ppc := qemu-ppc
XTEST_FLAGS_ppc := -mcpu=750
# Test programs only: glibc's powerpc sin/cos execute mffscrni, which qemu-ppc 7.2 rejects
# (750-class hardware treats it as mffs): link tests/unit/xtest_trig_ppc.c's sin/cos instead,
# and keep gcc from fusing sin and cos into libm's sincos.
XTEST_TESTFLAGS_ppc := -fno-builtin
XTEST_EXTRA_ppc := tests/unit/xtest_trig_ppc.c

define XTEST_RULES
$(BUILD)/cross-test/$(1)/obj/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $$(@D)
	$(XTEST_PREFIX_$(1))gcc $(FSW_FLAGS) $(XTEST_FLAGS_$(1)) -c $$< -o $$@
$(BUILD)/cross-test/$(1)/unity.o: $(BOOTSTRAP_STAMP)
	@mkdir -p $$(@D)
	$(XTEST_PREFIX_$(1))gcc $(UNITY_FLAGS) $(XTEST_FLAGS_$(1)) -c $(UNITY_DIR)/src/unity.c -o $$@
$(BUILD)/cross-test/$(1)/test_%: tests/unit/test_%.c $(BUILD)/cross-test/$(1)/unity.o $(patsubst fsw/src/%.c,$(BUILD)/cross-test/$(1)/obj/%.o,$(FSW_SRC)) $(TEST_HDR)
	$(XTEST_PREFIX_$(1))gcc $(TEST_FLAGS) $(XTEST_FLAGS_$(1)) $(XTEST_TESTFLAGS_$(1)) -static $$< $(XTEST_EXTRA_$(1)) $(BUILD)/cross-test/$(1)/unity.o \
	    $(patsubst fsw/src/%.c,$(BUILD)/cross-test/$(1)/obj/%.o,$(FSW_SRC)) -lm -o $$@
endef
$(foreach t,$(XTEST_TARGETS),$(eval $(call XTEST_RULES,$(t))))
XTEST_BINS := $(foreach t,$(XTEST_TARGETS),$(patsubst tests/unit/%.c,$(BUILD)/cross-test/$(t)/%,$(TEST_SRC)))

XTEST_RUN := $(foreach t,$(XTEST_TARGETS),$(patsubst tests/unit/%.c,$(XTEST_QEMU_$(t))@$(BUILD)/cross-test/$(t)/%,$(TEST_SRC)))

cross-test: $(XTEST_BINS)
	tools/run_tests.sh --no-pytest $(XTEST_RUN)

# make test also covers the onboard targets when their toolchains are installed (the bootstrap
# installs them when run as root, so CI always has them).
HAVE_CROSS := $(shell command -v arm-none-eabi-gcc >/dev/null && command -v riscv64-unknown-elf-gcc >/dev/null && \
                command -v powerpc-linux-gnu-gcc >/dev/null && command -v arm-linux-gnueabihf-gcc >/dev/null && \
                command -v qemu-arm >/dev/null && command -v qemu-ppc >/dev/null && echo yes)

# ---- static analysis ----
LINT_C := $(FSW_SRC) $(NODE_SRC) $(CLI_SRC) $(wildcard tools/gss_design/*.c) tools/bench/bench_step.c
LINT_INC := -Ifsw/include -Itools/cli -Itools/gss_design -isystem $(LCMGEN_DIR)/c -isystem $(LCM_SP)/include
# cppcheck: every check on our C (not the tests: Unity's macros defeat its data flow), then
# "unused function" over the whole project, tests included, so that it means unused anywhere.
# Third-party (LCM, Unity) and generated code is not ours to lint.
lint: $(LCMGEN_STAMP)
	clang-tidy --quiet $(LINT_C) -- -std=c99 -D_POSIX_C_SOURCE=200809L $(LINT_INC)
	cppcheck --enable=warning,style,performance,portability --std=c99 --quiet --inline-suppr \
	    --error-exitcode=1 -Ifsw/include -Itools/cli -Itools/gss_design \
	    fsw/src sil/node tools/cli tools/gss_design tools/bench
	cppcheck --enable=unusedFunction --std=c99 --quiet --inline-suppr --error-exitcode=1 \
	    -Ifsw/include -Itools/cli -Itools/gss_design -Itests/unit \
	    fsw/src sil/node tools/cli tools/gss_design tools/bench tests/unit
	cppcheck --std=c99 --quiet --addon=misra --inline-suppr --error-exitcode=1 \
	    --suppress=missingIncludeSystem -Ifsw/include fsw/src
	@echo "lint: clang-tidy, cppcheck and cppcheck's MISRA C:2012 addon (fsw/) found nothing"

# MISRA C:2012 over fsw/ without the inline deviations: what each deviation covers
# (fsw/MISRA.md records them; `make lint` is the gate).
misra-report:
	@mkdir -p $(BUILD)/lint
	cppcheck --std=c99 --quiet --addon=misra --suppress=missingIncludeSystem -Ifsw/include fsw/src \
	    2> $(BUILD)/lint/misra.txt || true
	@grep -oE '\[misra-c2012-[0-9.]+\]' $(BUILD)/lint/misra.txt | sort | uniq -c | sort -rn > $(BUILD)/lint/misra-summary.txt
	@echo "findings without the inline deviations (rule: count):"
	@cat $(BUILD)/lint/misra-summary.txt
	@echo "inline deviations in fsw/ (rule: count):"
	@grep -rhoE 'cppcheck-suppress misra-c2012-[0-9.]+ ; D[0-9]+' fsw | sort | uniq -c | sort -rn

# ---- bug hunting: sanitizers, fuzzing, valgrind ----
# make test-sanitize: the Unity suites and the flight node built with AddressSanitizer and
# UndefinedBehaviorSanitizer (gcc); the node then flies a short faults_1d SIL run.
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_DIR := $(BUILD)/sanitize
SAN_FSW_OBJ := $(patsubst fsw/src/%.c,$(SAN_DIR)/obj/%.o,$(FSW_SRC))
SAN_TESTS := $(patsubst tests/unit/%.c,$(SAN_DIR)/%,$(TEST_SRC))
$(SAN_DIR)/obj/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(WARN) -O1 -g $(SAN_FLAGS) -fno-math-errno -Ifsw/include -c $< -o $@
$(SAN_DIR)/unity.o: $(BOOTSTRAP_STAMP)
	@mkdir -p $(@D)
	$(CC) $(UNITY_FLAGS) $(SAN_FLAGS) -c $(UNITY_DIR)/src/unity.c -o $@
$(SAN_DIR)/test_%: tests/unit/test_%.c $(SAN_DIR)/unity.o $(SAN_FSW_OBJ) $(TEST_HDR) $(FSW_HDR)
	$(CC) $(TEST_FLAGS) $(SAN_FLAGS) $< $(SAN_DIR)/unity.o $(SAN_FSW_OBJ) -lm -o $@
$(SAN_DIR)/gss-node: $(NODE_SRC) sil/node/node_core.h $(CLI_SRC) $(CLI_HDR) $(SAN_FSW_OBJ) $(FSW_HDR) $(LCMGEN_OBJ)
	$(CC) $(HOST_FLAGS) $(SAN_FLAGS) -D_POSIX_C_SOURCE=200809L -Itools/cli -isystem $(LCMGEN_DIR)/c \
	    -isystem $(LCM_SP)/include $(NODE_SRC) $(CLI_SRC) $(LCMGEN_OBJ) $(SAN_FSW_OBJ) \
	    -L$(LCM_SP)/lib -Wl,-rpath,$(abspath $(LCM_SP)/lib) -llcm -lm -o $@
test-sanitize: $(SAN_TESTS) $(SAN_DIR)/gss-node sil-build
	tools/run_tests.sh --no-pytest $(SAN_TESTS) \
	    --check "sanitized node in the SIL=tools/sil_check.sh sanitize $(SAN_DIR)/gss-node"

# make fuzz [FUZZ_SECONDS=N]: libFuzzer (clang) with ASan+UBSan on the node's decode-and-step
# path and on the flag parser, N seconds each (seed corpora in tests/fuzz/corpus/, new inputs
# kept in build/fuzz/). Fails on any crash, sanitizer report or broken invariant.
CLANG := $(shell command -v clang-14 || command -v clang)
FUZZ_SECONDS ?= 30
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_FLAGS := -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
              -fno-math-errno -Ifsw/include
$(FUZZ_DIR)/fuzz_node: tests/fuzz/fuzz_node.c $(NODE_SRC) sil/node/node_core.h $(FSW_SRC) $(FSW_HDR) $(LCMGEN_STAMP)
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) -Isil/node -isystem $(LCMGEN_DIR)/c -isystem $(LCM_SP)/include \
	    tests/fuzz/fuzz_node.c sil/node/node_core.c $(FSW_SRC) $(LCMGEN_DIR)/c/gss/*.c \
	    -L$(LCM_SP)/lib -Wl,-rpath,$(abspath $(LCM_SP)/lib) -llcm -lm -o $@
$(FUZZ_DIR)/fuzz_cli: tests/fuzz/fuzz_cli.c $(CLI_SRC) $(CLI_HDR) $(FSW_SRC) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) -Itools/cli tests/fuzz/fuzz_cli.c $(CLI_SRC) $(FSW_SRC) -lm -o $@
fuzz: $(FUZZ_DIR)/fuzz_node $(FUZZ_DIR)/fuzz_cli
	@mkdir -p $(FUZZ_DIR)/corpus-node $(FUZZ_DIR)/corpus-cli
	$(FUZZ_DIR)/fuzz_node -max_total_time=$(FUZZ_SECONDS) -close_fd_mask=2 -print_final_stats=1 \
	    $(FUZZ_DIR)/corpus-node tests/fuzz/corpus/node
	$(FUZZ_DIR)/fuzz_cli -max_total_time=$(FUZZ_SECONDS) -close_fd_mask=2 -print_final_stats=1 \
	    $(FUZZ_DIR)/corpus-cli tests/fuzz/corpus/cli

# make valgrind: memcheck on the flight node over a short faults_1d SIL run; zero errors.
valgrind: sil-build
	tools/sil_check.sh valgrind $(GSS_NODE)

# Flight objects must not need allocation or stdio (docs/design.md 3).
check-symbols: $(FSW_OBJ)
	tools/check_symbols.sh nm $(FSW_OBJ)

# libFuzzer needs clang and its runtime (libclang-rt-14-dev): probed only when make test runs.
HAVE_FUZZ = $(shell test -n "$(CLANG)" && printf 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' | \
              $(CLANG) -x c -fsanitize=fuzzer - -o /dev/null 2>/dev/null && echo yes)
test: all $(if $(HAVE_CROSS),$(XTEST_BINS))
	tools/run_tests.sh $(TEST_BIN) $(if $(HAVE_CROSS),$(XTEST_RUN) --check "make cross=$(MAKE) --no-print-directory cross" \
	    --check "make lint=$(MAKE) --no-print-directory lint") \
	    --check "make test-sanitize=$(MAKE) --no-print-directory test-sanitize" \
	    --check "make valgrind=$(MAKE) --no-print-directory valgrind" \
	    $(if $(HAVE_FUZZ),--check "make fuzz (30 s per harness)=$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=30")

design: $(GSS_DESIGN)
	$(GSS_DESIGN)

# Instruction counts per flight-path call (callgrind) and the bounds' figures of merit.
$(BUILD)/bench/bench_step: tools/bench/bench_step.c $(FSW_LIB) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) $< $(FSW_LIB) -o $@

bench: all $(BUILD)/bench/bench_step
	tools/bench.sh

# SIL: make sil [SCENARIO=name] [DAYS=n] [OUT=dir]  (scenarios in sil/scenarios/)
SCENARIO ?= paper
DAYS ?=
OUT ?= out/$(SCENARIO)
sil: all
	$(PY) -m sil.run --scenario sil/scenarios/$(SCENARIO).toml --out $(OUT) $(if $(DAYS),--duration-days $(DAYS))

# The bounds report for the paper's scenario (or pass gss-design flags in REPORT_FLAGS).
REPORT_FLAGS ?=
report-bounds: all
	$(PY) -m tools.bounds_report --out $(BUILD)/report/bounds $(REPORT_FLAGS)

# Bound tightness over a grid of configurations (about a minute on 2 cores): the table in
# docs/bounds-grid.md, every design's ratios in build/report/bounds-grid/grid.json
report-bounds-grid: all
	$(PY) -m tools.bounds_grid --out $(BUILD)/report/bounds-grid --doc docs/bounds-grid.md

# The adversarial audit of the onboard guarantee on the real flight step (gss-node --pipe):
# every configuration of tools/flight_audit.py's grid x adversaries x fix ages, 600 cycles each.
audit: all
	$(PY) -m tools.flight_audit --steps 600 --out $(BUILD)/report/audit/audit.json

# Mutation check: each fix of the guarantee undone in a temporary copy; its tests must fail.
mutation: all
	$(PY) -m tools.mutation_check

lyapunov: all
	$(PY) -m tools.lyapunov_synth.report --out $(BUILD)/report/lyapunov

clean:
	rm -rf $(BUILD)/obj $(BUILD)/lib $(BUILD)/bin $(BUILD)/tests $(BOOTSTRAP_STAMP)

distclean:
	rm -rf $(BUILD) $(VENV)
