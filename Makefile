# GEO station-keeping flight software: the one entry point.
#   make            bootstrap, then build the fsw library, the unit tests and gss-design
#   make test       build and run every test suite; ends with "N passed, N failed"
#   make design     print the paper's design and bounds (gss-design with defaults)
#   make report-bounds  bounds table and projection plots in build/report/bounds/
#   make report-bounds-grid  tightness of every method over a grid of configurations
#   make audit          adversarial audit of the onboard guarantee (gss-node --pipe)
#   make mutation       each guarantee fix undone in a copy: its tests must fail
#   make same-behaviour BASE=REV  trajectories and design blobs byte for byte against revision REV
#   make verify     the tests longer than make test allows (pytest marker "verify")
#   make bench      instructions per flight-path call (callgrind), bound tightness, SIL throughput
#   make cross      cross builds of fsw/ for the onboard targets and their code-size/stack report
#   make lint       clang-tidy, cppcheck, MISRA (fsw/), clang-format check, ruff
#   make format     apply clang-format to the project's C and ruff's fixes to its Python
#   make coverage   line/branch coverage of fsw/ (gcovr, Unity suites) and of the Python (pytest-cov)
#   make example    build and run examples/flight_loop (the flight step in a bare loop)
#   make sil        the SIL run of the paper's scenario with its report (SCENARIO=, DAYS=, OUT=, DESIGN=ground)
#   make pil        the same run with the flight node on an emulated Cortex-M7 (SCENARIO=, DAYS=, OUT=, DESIGN=ground)
#   make campaign   a Monte Carlo campaign of SIL runs on Dask (CAMPAIGN=, OUT=, WORKERS=, SCHEDULER=)
#   make plant-accuracy  the SIL plant against its reference mode over 30 days of free drift
#                   (DAYS=, PEER=csv of an external propagator), report in build/report/plant/
#   make plant-peer the same against Basilisk (PyPI, in build/peer-venv), DAYS= (not in make test)
#   make lyapunov   statistical Lyapunov synthesis (seed 002): Condor-E and the GEO loop, every
#                   method, report in build/report/lyapunov/
#   make cross-test the Unity suites for armhf and ppc under qemu-user
#   make test-sanitize / valgrind / fuzz   the bug hunters make test runs (ASan+UBSan, memcheck, libFuzzer)
#   make check-symbols / misra-report      flight objects' platform symbols; MISRA findings per deviation
#   make clean      remove the objects, libraries, programs and test binaries (keeps the other
#                   build/ outputs, build/third_party and .venv); make distclean removes build/ and .venv
# UNITY_DIR=/path/to/Unity uses your own Unity checkout instead of the fetched one.
# How a target runs: make builds (the prerequisites); the scripts in scripts/ run what was built
# (never make again). `make test` = every build below, then scripts/run_tests.sh over the suites
# and the checks of TEST_CHECKS.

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
# Public headers are fsw/include/ (gss_flight.h and what it includes); the modules' own headers
# are fsw/include/internal/ (FSW_INC: the library, its tests and the ground tools use them).
FSW_INC := -Ifsw/include -Ifsw/include/internal
FSW_FLAGS := $(WARN) -O2 -g -ffreestanding -fno-math-errno -ffunction-sections -fdata-sections \
             $(FSW_INC)
HOST_FLAGS := $(WARN) -O2 -g $(FSW_INC)
# Unity is third-party code: its own flags, not our -Werror set. Double support is on
# (cJSON's copy also turns it on in its tests/unity/examples/unity_config.h).
UNITY_FLAGS := -std=c99 -O1 -g -DUNITY_INCLUDE_DOUBLE= -DUNITY_DOUBLE_PRECISION=1e-12 -w
TEST_FLAGS := $(WARN) -O1 -g $(FSW_INC) -Itools/gss_design -Itests/unit -I$(UNITY_DIR)/src \
              -DUNITY_INCLUDE_DOUBLE= -DUNITY_DOUBLE_PRECISION=1e-12

BOOTSTRAP_STAMP := $(BUILD)/.bootstrap.stamp

FSW_SRC := $(wildcard fsw/src/*.c)
FSW_OBJ := $(patsubst fsw/src/%.c,$(BUILD)/obj/fsw/%.o,$(FSW_SRC))
FSW_LIB := $(BUILD)/lib/libgssfsw.a
FSW_HDR := $(wildcard fsw/include/*.h fsw/include/internal/*.h)

TEST_SRC := $(wildcard tests/unit/test_*.c)
TEST_BIN := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TEST_HDR := $(wildcard tests/unit/*.h)
UNITY_OBJ := $(BUILD)/obj/unity/unity.o

GSS_DESIGN := $(BUILD)/bin/gss-design
NAMES_JSON := $(BUILD)/gss_names.json
GSS_NODE := $(BUILD)/bin/gss-node

# LCM from the pinned PyPI package: lcm-gen, liblcm and headers live in the venv's site-packages
# (asked from the venv's Python once it exists, not spelled with a version).
LCM_SP = $(shell $(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])' 2>/dev/null)
LCM_GEN = $(LCM_SP)/bin/lcm-gen
# LCM's headers and the generated code are third-party / generated: -isystem, not our -Werror set.
LCM_CFLAGS = -isystem $(LCMGEN_DIR)/c -isystem $(LCM_SP)/include
LCM_LIBS = -L$(LCM_SP)/lib -Wl,-rpath,$(abspath $(LCM_SP)/lib) -llcm
LCM_TYPES := $(wildcard sil/lcm/*.lcm)
LCMGEN_DIR := $(BUILD)/lcmgen
LCMGEN_STAMP := $(LCMGEN_DIR)/.stamp
LCMGEN_C := $(patsubst sil/lcm/%.lcm,$(LCMGEN_DIR)/c/gss/gss_%.c,$(LCM_TYPES))

.PHONY: verify same-behaviour all bootstrap lib tests tools sil-build sil pil pil-build campaign economy truth-table plant-accuracy plant-peer cross cross-test lint format misra-report test check-symbols design bench report-bounds report-bounds-grid audit mutation lyapunov test-sanitize fuzz valgrind coverage example clean distclean

all: $(BOOTSTRAP_STAMP) lib tests tools sil-build example-build

bootstrap: $(BOOTSTRAP_STAMP)
$(BOOTSTRAP_STAMP): scripts/bootstrap.sh requirements.txt pyproject.toml
	scripts/bootstrap.sh
	@mkdir -p $(@D) && touch $@

lib: $(FSW_LIB)
tests: $(TEST_BIN)
tools: $(GSS_DESIGN) $(NAMES_JSON)

$(BUILD)/obj/fsw/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(FSW_FLAGS) -c $< -o $@

$(FSW_LIB): $(FSW_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	ar rcs $@ $^

# The host command-line library (gss-design and gss-node).
CLI_SRC := cli/gss_cli.c
CLI_HDR := cli/gss_cli.h
# Ground-only reference bounds (the exact worst case, eq. 28, the Lyapunov estimate).
REF_SRC := tools/gss_design/reference_bounds.c
REF_HDR := tools/gss_design/reference_bounds.h

BOX_SRC := tools/gss_design/box_design.c
$(GSS_DESIGN): tools/gss_design/gss_design.c $(REF_SRC) $(REF_HDR) $(BOX_SRC) tools/gss_design/box_design.h $(CLI_SRC) $(CLI_HDR) $(FSW_LIB) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) -Itools/gss_design -Icli tools/gss_design/gss_design.c $(REF_SRC) $(BOX_SRC) $(CLI_SRC) $(FSW_LIB) -lm -o $@

# The C side's names and defaults for the Python side (gsscommon/names.py reads this).
$(NAMES_JSON): $(GSS_DESIGN)
	$(GSS_DESIGN) --names > $@.tmp && mv $@.tmp $@

# examples/: the flight step in a bare loop, with the public headers only (-Ifsw/include).
EXAMPLE := $(BUILD)/examples/flight_loop
$(EXAMPLE): examples/flight_loop.c examples/toy_plant.h $(FSW_LIB) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(WARN) -O2 -g -Ifsw/include $< $(FSW_LIB) -o $@
example-build: $(EXAMPLE)
example: $(EXAMPLE)
	$(EXAMPLE)

$(UNITY_OBJ): $(BOOTSTRAP_STAMP)
	@mkdir -p $(@D)
	$(CC) $(UNITY_FLAGS) -c $(UNITY_DIR)/src/unity.c -o $@

# test_bounds also checks the ground-only Lyapunov estimate (reference_bounds.c).
TEST_EXTRA_test_bounds := $(REF_SRC)
$(BUILD)/tests/%: tests/unit/%.c $(UNITY_OBJ) $(FSW_LIB) $(TEST_HDR) $(FSW_HDR) $(REF_SRC) $(REF_HDR)
	@mkdir -p $(@D)
	$(CC) $(TEST_FLAGS) $< $(TEST_EXTRA_$*) $(UNITY_OBJ) $(FSW_LIB) -lm -o $@

# LCM bindings (C for the node, Python for the plant), generated at build time; a .pth file puts
# the Python ones on the venv's path (not from a tree that borrows another tree's venv through a
# symlink, as make mutation's copies do: the types are the same, the path would dangle).
$(LCMGEN_STAMP): $(LCM_TYPES) $(BOOTSTRAP_STAMP)
	rm -rf $(LCMGEN_DIR) && mkdir -p $(LCMGEN_DIR)/c/gss $(LCMGEN_DIR)/python
	$(LCM_GEN) -c --c-cpath $(LCMGEN_DIR)/c/gss --c-hpath $(LCMGEN_DIR)/c/gss --cinclude gss $(LCM_TYPES)
	$(LCM_GEN) -p --ppath $(LCMGEN_DIR)/python $(LCM_TYPES)
	[ -L $(VENV) ] || echo "$(abspath $(LCMGEN_DIR)/python)" > $(LCM_SP)/gss_lcmgen.pth
	touch $@

# The flight node: the only program that links liblcm (generated code: its own flags).
LCMGEN_OBJ := $(BUILD)/obj/lcmgen/lcmgen.o
$(LCMGEN_OBJ): $(LCMGEN_STAMP)
	@mkdir -p $(@D)
	cat $(LCMGEN_DIR)/c/gss/*.c > $(BUILD)/obj/lcmgen/all_types.c
	$(CC) -std=c99 -O2 -g -w $(LCM_CFLAGS) -c $(BUILD)/obj/lcmgen/all_types.c -o $@

NODE_SRC := sil/node/gss_node.c node/node_core.c sil/node/node_lcm.c
NODE_FLAGS = -D_POSIX_C_SOURCE=200809L -Icli -Inode $(LCM_CFLAGS)
$(GSS_NODE): $(NODE_SRC) node/node_core.h sil/node/node_lcm.h $(CLI_SRC) $(CLI_HDR) $(FSW_LIB) $(FSW_HDR) $(LCMGEN_OBJ)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) $(NODE_FLAGS) $(NODE_SRC) $(CLI_SRC) $(LCMGEN_OBJ) $(FSW_LIB) $(LCM_LIBS) -lm -o $@

# Processor in the loop: the host bridge (LCM <-> the board's UART) and the board's image, the
# flight node on QEMU's mps2-an500 (Cortex-M7): the cross-built library, the node core and the
# command-line parser of gss-node, newlib (nano) for the parser's stdio and strtod only.
GSS_PIL_BRIDGE := $(BUILD)/bin/gss-pil-bridge
PIL_BRIDGE_SRC := sil/node/gss_pil_bridge.c sil/node/node_lcm.c node/pil_frame.c node/node_core.c
$(GSS_PIL_BRIDGE): $(PIL_BRIDGE_SRC) sil/node/node_lcm.h node/pil_frame.h $(CLI_SRC) $(CLI_HDR) $(FSW_LIB) $(LCMGEN_OBJ)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) $(NODE_FLAGS) $(PIL_BRIDGE_SRC) $(CLI_SRC) $(LCMGEN_OBJ) $(FSW_LIB) $(LCM_LIBS) -lm -o $@

BOARD_DIR := targets/mps2-an500
PIL_IMAGE := $(BUILD)/pil/gss-pil.elf
PIL_CC = arm-none-eabi-gcc $(CROSS_FLAGS_cortex-m7)
BOARD_FLAGS := $(WARN) -O2 -ffreestanding -fno-tree-loop-distribute-patterns -ffunction-sections -fdata-sections $(FSW_INC) -I$(BOARD_DIR)
# -u _printf_float: newlib-nano's printf prints doubles only when asked (gss-node's messages do)
BOARD_LINK := --specs=nano.specs -u _printf_float -nostartfiles -T $(BOARD_DIR)/link.ld -Wl,--gc-sections
PIL_SRC := $(BOARD_DIR)/pil_node.c $(BOARD_DIR)/syscalls.c $(BOARD_DIR)/board.c node/node_core.c node/pil_frame.c $(CLI_SRC)
$(PIL_IMAGE): $(PIL_SRC) $(BOARD_DIR)/startup.S $(BOARD_DIR)/link.ld $(BOARD_DIR)/board.h node/pil_frame.h node/node_core.h $(CLI_HDR) $(BUILD)/cross/cortex-m7/libgssfsw.a $(LCMGEN_STAMP)
	@mkdir -p $(@D)
	cat $(LCMGEN_DIR)/c/gss/*.c > $(@D)/lcm_types.c
	$(PIL_CC) -std=c99 -O2 -w -ffunction-sections -fdata-sections $(LCM_CFLAGS) -c $(@D)/lcm_types.c -o $(@D)/lcm_types.o
	$(PIL_CC) $(BOARD_FLAGS) -Icli -Inode $(LCM_CFLAGS) $(BOARD_LINK) -Wl,-Map=$(@D)/gss-pil.map \
	    $(PIL_SRC) $(BOARD_DIR)/startup.S $(@D)/lcm_types.o $(BUILD)/cross/cortex-m7/libgssfsw.a -lm -o $@
# The bare-metal example (docs/pil.md, "The bare-metal integrator's guide") and the board's instruction-count check: the
# cross-built library, the start-up code and board support, memcpy / memset from newlib's libc,
# nothing else (-nostdlib: no libgcc, no libm, no system calls). The example's host build prints
# the same outputs' CRC (make test compares them).
BAREMETAL_LINK := -nostdlib -nostartfiles -T $(BOARD_DIR)/link.ld -Wl,--gc-sections
EXAMPLE_M7 := $(BUILD)/pil/flight_loop_m7.elf
EXAMPLE_M7_HOST := $(BUILD)/examples/flight_loop_m7_host
ICOUNT_CHECK := $(BUILD)/pil/icount_check.elf
BOARD_DEPS := $(BOARD_DIR)/board.c $(BOARD_DIR)/board.h $(BOARD_DIR)/startup.S $(BOARD_DIR)/link.ld
$(EXAMPLE_M7): examples/baremetal/flight_loop_m7.c examples/toy_plant.h $(BOARD_DEPS) $(BUILD)/cross/cortex-m7/libgssfsw.a
	@mkdir -p $(@D)
	$(PIL_CC) $(BOARD_FLAGS) $(BAREMETAL_LINK) -Wl,-Map=$(@D)/flight_loop_m7.map $< $(BOARD_DIR)/board.c \
	    $(BOARD_DIR)/startup.S $(BUILD)/cross/cortex-m7/libgssfsw.a -lc_nano -o $@
$(ICOUNT_CHECK): $(BOARD_DIR)/icount_check.c $(BOARD_DEPS)
	@mkdir -p $(@D)
	$(PIL_CC) $(BOARD_FLAGS) $(BAREMETAL_LINK) $< $(BOARD_DIR)/board.c $(BOARD_DIR)/startup.S -o $@
WCET_IMAGE := $(BUILD)/pil/wcet.elf
$(WCET_IMAGE): $(BOARD_DIR)/wcet.c $(BOARD_DEPS) $(BUILD)/cross/cortex-m7/libgssfsw.a
	@mkdir -p $(@D)
	$(PIL_CC) $(BOARD_FLAGS) $(BAREMETAL_LINK) $< $(BOARD_DIR)/board.c $(BOARD_DIR)/startup.S \
	    $(BUILD)/cross/cortex-m7/libgssfsw.a -lc_nano -o $@
$(EXAMPLE_M7_HOST): examples/baremetal/flight_loop_m7.c examples/toy_plant.h $(FSW_LIB) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) -DGSS_EXAMPLE_HOST -Ifsw/include $< $(FSW_LIB) -lm -o $@
pil-build: $(GSS_PIL_BRIDGE) $(PIL_IMAGE) $(EXAMPLE_M7) $(ICOUNT_CHECK) $(EXAMPLE_M7_HOST) $(WCET_IMAGE)

# The plant's compiled core (sil/plant.py loads it with ctypes): the forces and SUNDIALS' ARKODE.
PLANT_LIB := $(BUILD)/lib/libgssplant.so
$(PLANT_LIB): sil/plant/gss_plant.c sil/plant/gss_plant.h
	@mkdir -p $(@D)
	$(CC) $(WARN) -O2 -g -fPIC -shared $< -o $@ -lsundials_arkode -lsundials_nvecserial -lm

# The flight library as a shared object for the ground tools and tests that call the onboard
# model from Python (tools/onboard_model.py): the same sources and flags, position-independent.
FSW_SO := $(BUILD)/lib/libgssfsw.so
$(FSW_SO): $(FSW_SRC) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(FSW_FLAGS) -fPIC -shared $(FSW_SRC) -o $@

sil-build: $(GSS_NODE) $(LCMGEN_STAMP) $(PLANT_LIB) $(FSW_SO)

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
                -fstack-usage -fcallgraph-info=su $(FSW_INC)

define CROSS_RULES
$(BUILD)/cross/$(1)/obj/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $$(@D)
	$(CROSS_PREFIX_$(1))gcc $(CROSS_COMMON) $(CROSS_FLAGS_$(1)) -c $$< -o $$@
$(BUILD)/cross/$(1)/libgssfsw.a: $(patsubst fsw/src/%.c,$(BUILD)/cross/$(1)/obj/%.o,$(FSW_SRC))
	rm -f $$@
	$(CROSS_PREFIX_$(1))ar rcs $$@ $$^
endef
$(foreach t,$(CROSS_TARGETS),$(eval $(call CROSS_RULES,$(t))))

CROSS_LIBS := $(foreach t,$(CROSS_TARGETS),$(BUILD)/cross/$(t)/libgssfsw.a)
CROSS_REPORT = $(PY) scripts/cross_report.py --build $(BUILD)/cross $(foreach t,$(CROSS_TARGETS),--target $(t)=$(CROSS_PREFIX_$(t)))
cross: $(BOOTSTRAP_STAMP) $(CROSS_LIBS) pil-build
	$(CROSS_REPORT)

# Unit tests on Linux-hosted 32-bit targets under qemu-user (static binaries).
XTEST_TARGETS := armhf ppc
XTEST_PREFIX_armhf := arm-linux-gnueabihf-
XTEST_QEMU_armhf := qemu-arm
XTEST_PREFIX_ppc := powerpc-linux-gnu-
XTEST_QEMU_ppc := qemu-ppc
XTEST_FLAGS_ppc := -mcpu=750
# Test programs only: glibc's powerpc sin/cos execute mffscrni, which qemu-ppc 7.2 rejects
# (750-class hardware treats it as mffs): link tests/unit/xtest_trig_ppc.c's sin/cos/atan2 instead,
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
$(BUILD)/cross-test/$(1)/test_%: tests/unit/test_%.c $(BUILD)/cross-test/$(1)/unity.o $(patsubst fsw/src/%.c,$(BUILD)/cross-test/$(1)/obj/%.o,$(FSW_SRC)) $(TEST_HDR) $(REF_SRC)
	$(XTEST_PREFIX_$(1))gcc $(TEST_FLAGS) $(XTEST_FLAGS_$(1)) $(XTEST_TESTFLAGS_$(1)) -static $$< $$(TEST_EXTRA_test_$$*) $(XTEST_EXTRA_$(1)) $(BUILD)/cross-test/$(1)/unity.o \
	    $(patsubst fsw/src/%.c,$(BUILD)/cross-test/$(1)/obj/%.o,$(FSW_SRC)) -lm -o $$@
endef
$(foreach t,$(XTEST_TARGETS),$(eval $(call XTEST_RULES,$(t))))
XTEST_BINS := $(foreach t,$(XTEST_TARGETS),$(patsubst tests/unit/%.c,$(BUILD)/cross-test/$(t)/%,$(TEST_SRC)))

XTEST_RUN := $(foreach t,$(XTEST_TARGETS),$(patsubst tests/unit/%.c,$(XTEST_QEMU_$(t))@$(BUILD)/cross-test/$(t)/%,$(TEST_SRC)))

cross-test: $(XTEST_BINS)
	scripts/run_tests.sh --no-pytest $(XTEST_RUN)


# ---- static analysis and formatting (scripts/lint.sh runs them) ----
LINT_C := $(FSW_SRC) $(NODE_SRC) $(CLI_SRC) $(wildcard tools/gss_design/*.c) scripts/bench/bench_step.c \
          examples/flight_loop.c sil/plant/gss_plant.c sil/node/gss_pil_bridge.c node/pil_frame.c
# Every C file of ours that clang-format checks (not third-party, not generated).
FORMAT_C := $(wildcard fsw/src/*.c fsw/include/*.h fsw/include/internal/*.h cli/*.[ch] tools/gss_design/*.[ch] \
              sil/node/*.[ch] node/*.[ch] sil/plant/*.[ch] scripts/bench/*.c examples/*.[ch] examples/baremetal/*.c \
              targets/mps2-an500/*.[ch] tests/unit/*.c tests/unit/test_util.h tests/fuzz/*.c)
# tests/unit/ref_vectors.h is generated (tests/ref/gen_vectors.py): not formatted.
export LINT_C FORMAT_C LCMGEN_DIR
lint: $(LCMGEN_STAMP)
	LCM_SP=$(LCM_SP) scripts/lint.sh

format: $(BOOTSTRAP_STAMP)
	$(VENV)/bin/clang-format -i $(FORMAT_C)
	$(VENV)/bin/ruff check --fix --quiet .

# MISRA C:2012 over fsw/ without the project's deviations: what each deviation covers
# (fsw/MISRA.md records them; `make lint` is the gate).
misra-report:
	@mkdir -p $(BUILD)/lint
	cppcheck --std=c99 --quiet --addon=misra --suppress=missingIncludeSystem $(FSW_INC) fsw/src \
	    2> $(BUILD)/lint/misra.txt || true
	@grep -oE '\[misra-c2012-[0-9.]+\]' $(BUILD)/lint/misra.txt | sort | uniq -c | sort -rn > $(BUILD)/lint/misra-summary.txt
	@echo "findings without the deviations (rule: count):"
	@cat $(BUILD)/lint/misra-summary.txt
	@echo "inline deviations in fsw/ (rule: count):"
	@grep -rhoE 'cppcheck-suppress misra-c2012-[0-9.]+ ; D[0-9]+' fsw | sort | uniq -c | sort -rn
	@echo "project-level deviations (fsw/misra-suppressions.txt):"
	@grep -v '^#' fsw/misra-suppressions.txt

# ---- bug hunting: sanitizers, fuzzing, valgrind ----
# make test-sanitize: the Unity suites and the flight node built with AddressSanitizer and
# UndefinedBehaviorSanitizer (gcc); the node then flies a short faults_1d SIL run.
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_DIR := $(BUILD)/sanitize
SAN_FSW_OBJ := $(patsubst fsw/src/%.c,$(SAN_DIR)/obj/%.o,$(FSW_SRC))
SAN_TESTS := $(patsubst tests/unit/%.c,$(SAN_DIR)/%,$(TEST_SRC))
$(SAN_DIR)/obj/%.o: fsw/src/%.c $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(WARN) -O1 -g $(SAN_FLAGS) -fno-math-errno $(FSW_INC) -c $< -o $@
$(SAN_DIR)/unity.o: $(BOOTSTRAP_STAMP)
	@mkdir -p $(@D)
	$(CC) $(UNITY_FLAGS) $(SAN_FLAGS) -c $(UNITY_DIR)/src/unity.c -o $@
$(SAN_DIR)/test_%: tests/unit/test_%.c $(SAN_DIR)/unity.o $(SAN_FSW_OBJ) $(TEST_HDR) $(FSW_HDR) $(REF_SRC)
	$(CC) $(TEST_FLAGS) $(SAN_FLAGS) $< $(TEST_EXTRA_test_$*) $(SAN_DIR)/unity.o $(SAN_FSW_OBJ) -lm -o $@
$(SAN_DIR)/gss-node: $(NODE_SRC) node/node_core.h $(CLI_SRC) $(CLI_HDR) $(SAN_FSW_OBJ) $(FSW_HDR) $(LCMGEN_OBJ)
	$(CC) $(HOST_FLAGS) $(SAN_FLAGS) $(NODE_FLAGS) $(NODE_SRC) $(CLI_SRC) $(LCMGEN_OBJ) $(SAN_FSW_OBJ) \
	    $(LCM_LIBS) -lm -o $@
SANITIZE_CHECK = scripts/sanitize.sh $(SAN_DIR)
test-sanitize: $(SAN_TESTS) $(SAN_DIR)/gss-node sil-build
	$(SANITIZE_CHECK)

# make fuzz [FUZZ_SECONDS=N]: libFuzzer (clang) with ASan+UBSan on the node's decode-and-step
# path, on the flag parser and on the design blob's load, N seconds each (seed corpora in tests/fuzz/corpus/, new inputs
# kept in build/fuzz/). Fails on any crash, sanitizer report or broken invariant.
CLANG := $(shell command -v clang-14 || command -v clang)
FUZZ_SECONDS ?= 30
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_FLAGS := -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
              -fno-math-errno $(FSW_INC)
FUZZ_BINS := $(FUZZ_DIR)/fuzz_node $(FUZZ_DIR)/fuzz_cli $(FUZZ_DIR)/fuzz_design
$(FUZZ_DIR)/fuzz_node: tests/fuzz/fuzz_node.c $(NODE_SRC) node/node_core.h $(FSW_SRC) $(FSW_HDR) $(LCMGEN_STAMP)
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) -Inode $(LCM_CFLAGS) tests/fuzz/fuzz_node.c node/node_core.c $(FSW_SRC) \
	    $(LCMGEN_DIR)/c/gss/*.c $(LCM_LIBS) -lm -o $@
$(FUZZ_DIR)/fuzz_cli: tests/fuzz/fuzz_cli.c $(CLI_SRC) $(CLI_HDR) $(FSW_SRC) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) -Icli tests/fuzz/fuzz_cli.c $(CLI_SRC) $(FSW_SRC) -lm -o $@
$(FUZZ_DIR)/fuzz_design: tests/fuzz/fuzz_design.c $(FSW_SRC) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) tests/fuzz/fuzz_design.c $(FSW_SRC) -lm -o $@
fuzz: $(FUZZ_BINS)
	scripts/fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS)

# make valgrind: memcheck on the flight node over a short faults_1d SIL run; zero errors.
VALGRIND_CHECK = scripts/sil_check.sh valgrind $(GSS_NODE)
valgrind: sil-build
	$(VALGRIND_CHECK)

# Flight objects must not need allocation or stdio (docs/design.md 3).
CHECK_SYMBOLS = scripts/check_symbols.sh nm $(FSW_OBJ)
check-symbols: $(FSW_OBJ)
	$(CHECK_SYMBOLS)

# ---- make test: build everything it runs, then run it ----
# The cross and lint checks need the toolchains (the bootstrap installs them when run as root,
# so CI always has them); libFuzzer needs clang and its runtime (libclang-rt-14-dev).
HAVE_CROSS := $(shell command -v arm-none-eabi-gcc >/dev/null && command -v riscv64-unknown-elf-gcc >/dev/null && \
                command -v powerpc-linux-gnu-gcc >/dev/null && command -v arm-linux-gnueabihf-gcc >/dev/null && \
                command -v qemu-arm >/dev/null && command -v qemu-ppc >/dev/null && \
                command -v qemu-system-arm >/dev/null && echo yes)
HAVE_FUZZ = $(shell test -n "$(CLANG)" && printf 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' | \
              $(CLANG) -x c -fsanitize=fuzzer - -o /dev/null 2>/dev/null && echo yes)
TEST_BUILD = all $(FSW_OBJ) $(SAN_TESTS) $(SAN_DIR)/gss-node $(if $(HAVE_CROSS),$(XTEST_BINS) $(CROSS_LIBS) pil-build) \
             $(if $(HAVE_FUZZ),$(FUZZ_BINS))
TEST_CHECKS = --check "check-symbols=$(CHECK_SYMBOLS)" \
    --check "example program=$(EXAMPLE)" \
    $(if $(HAVE_CROSS),--check "make cross=$(CROSS_REPORT)" --check "make lint=LCM_SP=$(LCM_SP) scripts/lint.sh") \
    --check "make test-sanitize=$(SANITIZE_CHECK)" \
    --check "make valgrind=$(VALGRIND_CHECK)" \
    $(if $(HAVE_FUZZ),--check "make fuzz (30 s per harness)=scripts/fuzz.sh $(FUZZ_DIR) 30")
test: $(TEST_BUILD)
	scripts/run_tests.sh $(TEST_BIN) $(if $(HAVE_CROSS),$(XTEST_RUN)) $(TEST_CHECKS)

# ---- coverage: fsw/ under the Unity suites (gcovr), the Python under pytest (pytest-cov) ----
COV_DIR := $(BUILD)/coverage
COV_TESTS := $(patsubst tests/unit/%.c,$(COV_DIR)/%,$(TEST_SRC))
$(COV_DIR)/test_%: tests/unit/test_%.c $(UNITY_OBJ) $(FSW_SRC) $(FSW_HDR) $(TEST_HDR) $(REF_SRC)
	@mkdir -p $(@D)
	$(CC) $(TEST_FLAGS) -O0 --coverage $< $(TEST_EXTRA_test_$*) $(FSW_SRC) $(UNITY_OBJ) -lm -o $@
coverage: all $(COV_TESTS)
	scripts/coverage.sh $(COV_DIR) $(COV_TESTS)

design: $(GSS_DESIGN)
	$(GSS_DESIGN)

# Instruction counts per flight-path call (callgrind), the bounds' figures of merit, the SIL's
# throughput and the Lyapunov synthesis timing: scripts/bench.py writes build/bench/report.md.
$(BUILD)/bench/bench_step: scripts/bench/bench_step.c $(FSW_LIB) $(FSW_HDR)
	@mkdir -p $(@D)
	$(CC) $(HOST_FLAGS) $< $(FSW_LIB) -o $@

bench: all cross $(BUILD)/bench/bench_step
	$(PY) scripts/bench.py

# Monte Carlo campaigns on Dask: make campaign CAMPAIGN=name [OUT=dir] [WORKERS=n] [SCHEDULER=tcp://host:port]
CAMPAIGN ?= smoke
campaign: all
	$(PY) -m sil.campaign --campaign sil/campaigns/$(CAMPAIGN).toml --out $(if $(filter command line environment,$(origin OUT)),$(OUT),out/campaign/$(CAMPAIGN)) \
		$(if $(WORKERS),--workers $(WORKERS)) $(if $(SCHEDULER),--scheduler $(SCHEDULER))

# The box law's table (docs/economy.md, README): make economy [DAYS=365]  (~15 min for a year)
economy: all
	$(PY) -m tools.economy_table --days $(or $(DAYS),365)

# The self-check against truths the flight is not told: make truth-table [DAYS=5] (docs/guarantee.md)
truth-table: all
	$(PY) -m tools.truth_table --days $(or $(DAYS),5)

# The plant's accuracy: make plant-accuracy [DAYS=30] [PEER=file.csv]  (docs/sil.md, "The plant")
plant-accuracy: all
	$(PY) -m tools.plant_accuracy --days $(or $(DAYS),30) $(if $(PEER),--peer $(PEER))
plant-peer: all
	DAYS=$(or $(DAYS),30) scripts/peer.sh

# SIL: make sil [SCENARIO=name] [DAYS=n] [OUT=dir] [DESIGN=ground]  (scenarios in sil/scenarios/)
SCENARIO ?= paper
DAYS ?=
OUT ?= out/$(SCENARIO)
sil: all
	$(PY) -m sil.run --scenario sil/scenarios/$(SCENARIO).toml --out $(OUT) $(if $(DAYS),--duration-days $(DAYS)) $(if $(DESIGN),--design $(DESIGN))

# Processor in the loop: the same run with the flight node on the emulated Cortex-M7 (docs/pil.md).
PIL_OUT = $(if $(filter command line environment,$(origin OUT)),$(OUT),out/pil/$(SCENARIO))
pil: all pil-build
	$(PY) -m sil.run --pil --scenario sil/scenarios/$(SCENARIO).toml --out $(PIL_OUT) $(if $(DAYS),--duration-days $(DAYS)) $(if $(DESIGN),--design $(DESIGN))

# The bounds report for the paper's scenario (or pass gss-design flags in REPORT_FLAGS).
REPORT_FLAGS ?=
# With REPORT_FLAGS the report goes to its own folder (named by a hash of the flags), so that a
# custom design never overwrites the default report.
REPORT_BOUNDS_OUT = $(BUILD)/report/bounds$(if $(strip $(REPORT_FLAGS)),-$(shell printf '%s' '$(REPORT_FLAGS)' | sha1sum | cut -c1-8))
report-bounds: all
	$(PY) -m tools.bounds_report --out $(REPORT_BOUNDS_OUT) $(REPORT_FLAGS)

# Bound tightness over a grid of configurations (about a minute on 2 cores): the table in
# docs/bounds-grid.md, every design's ratios in build/report/bounds-grid/grid.json
report-bounds-grid: all
	$(PY) -m tools.bounds_grid --out $(BUILD)/report/bounds-grid --doc docs/bounds-grid.md

# The adversarial audit of the onboard guarantee on the real flight step (gss-node --pipe):
# every configuration of tools/flight_audit.py's grid x adversaries x fix ages, 600 cycles each.
audit: all
	$(PY) -m tools.flight_audit --steps 600 --out $(BUILD)/report/audit/audit.json

# The tests longer than make test's time allows (pytest marker "verify"; each has a short variant
# in make test): make verify.
verify: all
	$(PY) -m pytest tests/python -q -p no:cacheprovider -m verify

# A restructuring changes no behaviour: make same-behaviour BASE=REV [DAYS=3] builds REV beside
# this tree and compares the trajectories and design blobs byte for byte (scripts/same_behaviour.sh).
same-behaviour: all
	scripts/same_behaviour.sh $(or $(BASE),HEAD) $(or $(DAYS),3)

# Mutation check: each fix of the guarantee undone in a temporary copy; its tests must fail.
mutation: all
	$(PY) -m tools.mutation_check

lyapunov: all
	$(PY) -m tools.lyapunov_synth.report --out $(BUILD)/report/lyapunov

clean:
	rm -rf $(BUILD)/obj $(BUILD)/lib $(BUILD)/bin $(BUILD)/tests $(BUILD)/examples $(BOOTSTRAP_STAMP)

distclean:
	rm -rf $(BUILD) $(VENV)
