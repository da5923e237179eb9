# Breakshot — build, test, demo and benchmarks.  `make help` lists the targets.
#
# Two build flavours in separate folders: $(BUILD) (optimised, -O2) and $(BUILD)/asan
# (-fsanitize=address,undefined).  Programs land in $(BUILD)/bin.  The layers (README, "Layout"):
# the engine modules common/, sim/, render/ and streak/ go into the libraries with lib/ (the public
# API); the programs' entries are under tools/ (tools/sim, tools/render, tools/streak, tools/study),
# the benchmarks under bench/, the scripts behind `make` in tools/scripts/.

BUILD   ?= build
OUT     ?= out
VERSION := 0.1.0

CC      ?= cc
CXX     ?= c++
ifeq ($(origin CC),default)
CC      := gcc
endif
ifeq ($(origin CXX),default)
CXX     := g++
endif

# Debian packages the project needs.  `make deps` installs whichever are missing.
DEB_PKGS := build-essential pkg-config libopenimageio-dev openimageio-tools libfyaml-dev \
            libcriterion-dev libopencv-dev libavutil-dev nlohmann-json3-dev gnuplot-nox fonts-dejavu-core jq \
            python3-cffi python3-numpy python3-pytest python3-opencv python3-venv python3-pip python3-setuptools \
            libopenmpi-dev openmpi-bin \
            clang libclang-rt-14-dev libomp-14-dev zlib1g-dev
# What only `make bench` needs (installed by it, not by `make deps` or `make test`): the Embree
# peer of the rendering benchmark (bench/peer/embree_seed.c).
BENCH_DEB_PKGS := libembree-dev
# ... and the pooltool peer of the break (tools/scripts/pooltool-breaks.py, `make pooltool-breaks`):
# pooltool's dependencies that Debian packages (it also wants cattrs and numpy-quaternion, which
# Debian does not package, and panda3d for its GUI: the script replaces those by inert modules).
POOLTOOL_DEB_PKGS := python3-numba python3-scipy python3-attr python3-msgpack python3-msgpack-numpy \
            python3-yaml python3-click python3-pil python3-h5py python3-rich
BENCH_DEB_PKGS += $(POOLTOOL_DEB_PKGS)
# Optional, installed by `make deps-optional` only: Debian's PyTorch, for the one test that runs a
# torch.utils.data.DataLoader over breakshot.dataset.Dataset (python/tests/test_dataset.py; skipped
# without it). 31 packages, 48 MB to download, 328 MB installed, 102 s to install on the 2-core
# test machine (apt-get install --no-install-recommends, 2026-12): too much for make deps, which
# make test runs, for a test of code that does not need torch.
OPTIONAL_DEB_PKGS := python3-torch

WARN     := -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Wstrict-prototypes \
            -Wmissing-prototypes -Wconversion -Wno-unused-parameter
CXXWARN  := -Wall -Wextra -Wshadow -Wconversion -Wno-unused-parameter
# Warnings are errors for every object gcc builds (library, programs, tests, benchmarks, the
# sanitized and fault-injection flavours); `make WERROR=` turns that off.  The fuzz flavour
# (clang, a different set of warnings) keeps them as warnings; `make check-clang` holds clang to
# the same standard.
WERROR   ?= -Werror
# -ffp-contract=off: no fused multiply-add contraction, so results do not depend on how the
# compiler schedules arithmetic (bit-identical output across builds of the same source).
OPT      := -O2 -g -ffp-contract=off -fno-math-errno
DEFS     := -DBREAKSHOT_VERSION=\"$(VERSION)\" -D_XOPEN_SOURCE=700

PKGS_C   := libfyaml
PKG_CFLAGS  = $(shell pkg-config --cflags $(PKGS_C) 2>/dev/null)
PKG_LIBS    = $(shell pkg-config --libs $(PKGS_C) 2>/dev/null)
OIIO_CFLAGS = $(shell pkg-config --cflags OpenImageIO 2>/dev/null)
OIIO_LIBS   = $(shell pkg-config --libs OpenImageIO 2>/dev/null) -lz
# OpenCV's headers are third-party: -isystem, so that -Wconversion and -Wshadow judge our code only
CV_CFLAGS   = $(patsubst -I%,-isystem %,$(shell pkg-config --cflags opencv4 libavutil 2>/dev/null))
CV_LIBS     = $(shell pkg-config --libs opencv4 libavutil 2>/dev/null)
CRIT_LIBS   = $(shell pkg-config --libs criterion 2>/dev/null)
# What the programs and libbreakshot.so link of OpenCV: the streak verifier's core and imgproc
# (22 shared libraries); OpenImageIO and the video writer are in the media module (lib/media/).
CV_CORE_LIBS = $(filter -L%,$(CV_LIBS)) -lopencv_imgproc -lopencv_core
CV_MEDIA_LIBS = $(filter -L%,$(CV_LIBS)) -lopencv_videoio -lopencv_imgproc -lopencv_core -lavutil
# the programs find the media module in ../lib, libbreakshot.so next to itself; bound at load
# (-z now: the few libraries left cost little to bind, and no lazy stub stays in the hot loops)
RPATH_BIN  := -Wl,-rpath,'$$ORIGIN/../lib'
RPATH_LIB  := -Wl,-rpath,'$$ORIGIN'
LEAN_LD    := -Wl,-O1 -Wl,--as-needed -Wl,-z,now

CFLAGS   ?=
CXXFLAGS ?=
# Every object may go into libbreakshot.so: position-independent, and only what the public header
# marks BS_API is exported from it (-fvisibility=hidden; BS_BUILDING_LIBRARY turns BS_API on;
# lib/breakshot.map hides what C++ headers instantiate with default visibility).
LIBFLAGS := -fPIC -fvisibility=hidden -DBS_BUILDING_LIBRARY
# The layers (README, "Layout"): each folder is compiled with only the include paths its layer may
# see, so that a backward include (the simulator including the renderer, a program including a
# module's internals) does not build; `make check-layers` proves it.  A file's folder picks its
# list; a folder without one sees nothing of the project (state its layer here first).  Every
# layer may see include/ (the public types, declared once there and used inside).
INCS_common       := -Icommon -Iinclude
INCS_sim          := -Isim -Icommon -Iinclude
INCS_render       := -Irender -Icommon -Iinclude
INCS_streak       := -Istreak -Icommon -Iinclude
INCS_lib          := -Iinclude -Ilib -Isim -Irender -Istreak -Icommon
INCS_lib/media    := -Ilib/media -Irender -Icommon -Iinclude
INCS_tools/sim    := -Iinclude -Icommon
INCS_tools/render := -Iinclude -Icommon
INCS_tools/streak := -Iinclude -Icommon -Ilib/media
INCS_tools/study  := -Iinclude -Itools/study -Icommon
INCS_bench        := -Iinclude -Isim -Irender -Istreak -Icommon
INCS_examples     := -Iinclude
# the tests and the fuzz and fault harnesses are white-box: every layer
INCS_tests        := -Iinclude -Ilib -Isim -Irender -Istreak -Icommon -Itools/study
INCS_tests/fuzz   := $(INCS_tests)
INCS_tests/fault  := $(INCS_tests)
# $(call incs,FILE): the include paths of FILE's folder
incs = $(INCS_$(patsubst %/,%,$(dir $(1))))
ALL_CFLAGS   = -std=c17 $(OPT) $(WARN) $(WERROR) $(DEFS) $(LIBFLAGS) -fopenmp $(call incs,$<) $(PKG_CFLAGS) $(SAN) $(CFLAGS)
ALL_CXXFLAGS = -std=c++17 $(OPT) $(CXXWARN) $(WERROR) $(DEFS) $(LIBFLAGS) -fopenmp $(call incs,$<) \
               $(OIIO_CFLAGS) $(CV_CFLAGS) $(SAN) $(CXXFLAGS)
LDLIBS_BASE  = $(PKG_LIBS) -lm -fopenmp $(SAN)

# ---- sources -------------------------------------------------------------------------------
COMMON_C   := $(wildcard common/*.c)
COMMON_CXX := $(wildcard common/*.cpp)
SIM_C      := $(wildcard sim/*.c)
RENDER_C   := $(wildcard render/*.c)
RENDER_CXX := $(wildcard render/*.cpp)
TOOLS_CXX  := $(wildcard streak/*.cpp)
API_SRC    := $(wildcard lib/*.c) $(wildcard lib/*.cpp)
# the code that calls OpenImageIO or OpenCV's video writer: the media module (lib/media/media.h)
MEDIA_SRC  := common/image_io.cpp common/glyphs.cpp render/video.cpp
MEDIA_SO   := libbreakshot-media.so.0
# everything libbreakshot.a and libbreakshot.so hold
LIB_SRC    := $(COMMON_C) $(COMMON_CXX) $(SIM_C) $(RENDER_C) $(RENDER_CXX) $(TOOLS_CXX) $(API_SRC)
SONAME     := libbreakshot.so.$(firstword $(subst ., ,$(VERSION)))
TEST_C     := tests/main.c $(wildcard tests/test_*.c) $(wildcard tests/test_*.cpp)
BENCH_C    := $(wildcard bench/*.c)
EXTRA_LIBS  = $(CV_LIBS) $(OIIO_LIBS) $(LDLIBS_BASE)
BENCHES    := $(patsubst bench/%.c,bench-%,$(BENCH_C))

# objects of a flavour: $(call objs,DIR,SOURCES)
objs = $(patsubst %.c,$(1)/obj/%.o,$(filter %.c,$(2))) $(patsubst %.cpp,$(1)/obj/%.o,$(filter %.cpp,$(2)))

define flavour
# $(1): build dir, $(2): extra sanitizer flags
$(1)/obj/%.o: %.c
	@mkdir -p $$(@D)
	$$(CC) $$(ALL_CFLAGS) -MMD -MP -c $$< -o $$@
$(1)/obj/%.o: %.cpp
	@mkdir -p $$(@D)
	$$(CXX) $$(ALL_CXXFLAGS) -MMD -MP -c $$< -o $$@

$(1)/lib/libbreakshot_common.a: $$(call objs,$(1),$$(COMMON_C))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/lib/libbreakshot_image.a: $$(call objs,$(1),$$(COMMON_CXX))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/lib/libbreakshot_sim.a: $$(call objs,$(1),$$(SIM_C))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/lib/libbreakshot_render.a: $$(call objs,$(1),$$(RENDER_C) $$(RENDER_CXX))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/lib/libbreakshot_streak.a: $$(call objs,$(1),$$(TOOLS_CXX))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^

$(1)/lib/libbreakshot_api.a: $$(call objs,$(1),$$(API_SRC))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
# the programs' side of the media module: the renderer without its OpenImageIO part, the stubs
# that load the module, and the image functions that need no image library
$(1)/lib/libbreakshot_render_core.a: $$(call objs,$(1),$$(filter-out $$(MEDIA_SRC),$$(RENDER_C) $$(RENDER_CXX)))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
# libbreakshot.a with the media module's stubs instead of its code (breakshot-study)
$(1)/lib/libbreakshot_lazy.a: $$(call objs,$(1),$$(filter-out $$(MEDIA_SRC),$$(LIB_SRC)) lib/media/stub.c)
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/lib/libbreakshot_media_stub.a: $$(call objs,$(1),lib/media/stub.c common/image_io_mem.cpp)
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/lib/$(MEDIA_SO): $$(call objs,$(1),$$(MEDIA_SRC) lib/media/module.cpp common/image_io_mem.cpp) $(1)/lib/libbreakshot_common.a lib/media/media.map
	@mkdir -p $$(@D)
	$$(CXX) -shared -Wl,-soname,$(MEDIA_SO) -Wl,--no-undefined -Wl,--version-script=lib/media/media.map -Wl,-O1 \
	    $$(filter %.o %.a,$$^) -o $$@ $$(OIIO_LIBS) $$(CV_MEDIA_LIBS) $$(LDLIBS_BASE)
# the installed libraries: every module in one archive and one shared object (versioned soname)
$(1)/lib/libbreakshot.a: $$(call objs,$(1),$$(LIB_SRC))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
# libbreakshot.so reaches OpenImageIO through the media module, like the programs
$(1)/lib/libbreakshot.so.$(VERSION): $$(call objs,$(1),$$(filter-out $$(MEDIA_SRC),$$(LIB_SRC)) lib/media/stub.c) lib/breakshot.map $(1)/lib/$(MEDIA_SO)
	@mkdir -p $$(@D)
	$$(CXX) -shared -Wl,-soname,$(SONAME) -Wl,--no-undefined -Wl,--version-script=lib/breakshot.map $$(RPATH_LIB) $$(LEAN_LD) \
	    $$(filter %.o,$$^) -o $$@ $$(CV_CORE_LIBS) $$(LDLIBS_BASE)
	ln -sf libbreakshot.so.$(VERSION) $(1)/lib/$(SONAME)
	ln -sf $(SONAME) $(1)/lib/libbreakshot.so

# The programs are drivers over the public API (the archives: a program that only simulates
# then links neither OpenImageIO nor OpenCV). breakshot-render and breakshot-streak load
# OpenImageIO and the video writer through the media module, on the first image they read,
# write or draw (lib/media/media.h); --version and --help never load it.
$(1)/bin/breakshot-sim: $(1)/obj/tools/sim/main.o $(1)/lib/libbreakshot_api.a $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_common.a
	@mkdir -p $$(@D)
	$$(CC) $$^ -o $$@ $$(LEAN_LD) $$(LDLIBS_BASE)
$(1)/bin/breakshot-render: $(1)/obj/tools/render/main.o $(1)/lib/libbreakshot_api.a $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_render_core.a $(1)/lib/libbreakshot_media_stub.a $(1)/lib/libbreakshot_common.a | $(1)/lib/$(MEDIA_SO)
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ $$(RPATH_BIN) $$(LEAN_LD) $$(LDLIBS_BASE)
$(1)/bin/breakshot-streak: $(1)/obj/tools/streak/main.o $(1)/lib/libbreakshot_api.a $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_render_core.a $(1)/lib/libbreakshot_streak.a $(1)/lib/libbreakshot_media_stub.a $(1)/lib/libbreakshot_common.a | $(1)/lib/$(MEDIA_SO)
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ $$(RPATH_BIN) $$(LEAN_LD) $$(CV_CORE_LIBS) $$(LDLIBS_BASE)
$(1)/bin/bench-api: $(1)/obj/bench/api.o $(1)/lib/libbreakshot_api.a $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_render.a $(1)/lib/libbreakshot_streak.a $(1)/lib/libbreakshot_image.a $(1)/lib/libbreakshot_common.a
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ $$(EXTRA_LIBS)
$(1)/bin/bench-streak: $(1)/obj/bench/streak.o $(1)/lib/libbreakshot_api.a $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_render.a $(1)/lib/libbreakshot_streak.a $(1)/lib/libbreakshot_image.a $(1)/lib/libbreakshot_common.a
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ $$(CV_LIBS) $$(OIIO_LIBS) $$(LDLIBS_BASE)
$(1)/bin/bench-%: $(1)/obj/bench/%.o $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_render.a $(1)/lib/libbreakshot_image.a $(1)/lib/libbreakshot_common.a
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ $$(CV_LIBS) $$(OIIO_LIBS) $$(LDLIBS_BASE)
# (a group: the study's members call the API, which comes before them in the list)
$(1)/bin/breakshot-tests: $$(call objs,$(1),$$(TEST_C)) $(1)/lib/libbreakshot_api.a $(1)/lib/libbreakshot_sim.a $(1)/lib/libbreakshot_render.a $(1)/lib/libbreakshot_streak.a $(1)/lib/libbreakshot_image.a $(1)/lib/libbreakshot_common.a
	@mkdir -p $$(@D)
	$$(CXX) -Wl,--start-group $$^ -Wl,--end-group -o $$@ $$(CRIT_LIBS) $$(CV_LIBS) $$(OIIO_LIBS) $$(LDLIBS_BASE)
endef

# A program is built once its entry file exists.
PROGRAMS := $(if $(wildcard tools/sim/main.c),breakshot-sim) $(if $(wildcard tools/render/main.c),breakshot-render) \
            $(if $(wildcard tools/streak/main.cpp),breakshot-streak)

$(eval $(call flavour,$(BUILD)))
$(eval $(call flavour,$(BUILD)/asan))
$(eval $(call flavour,$(BUILD)/fuzz))

$(BUILD)/asan/%: SAN := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
# The test runner keeps default visibility: Criterion's workers find the test functions by symbol.
$(BUILD)/obj/tests/%.o $(BUILD)/asan/obj/tests/%.o: LIBFLAGS :=

# ---- breakshot-study (issue 9): studies over threads, MPI ranks and scheduler array shards --------
# A driver over the public API (include/breakshot/breakshot.h) built against Debian's OpenMPI with
# mpicc's own flags.
STUDY_C    := $(filter-out tools/study/main.c,$(wildcard tools/study/*.c))
MPI_CFLAGS  = $(shell mpicc --showme:compile 2>/dev/null)
MPI_LIBS    = $(shell mpicc --showme:link 2>/dev/null)
define study_flavour
$(1)/obj/tools/study/%.o: CFLAGS += $$(MPI_CFLAGS)
$(1)/lib/libbreakshot_study.a: $$(call objs,$(1),$$(STUDY_C))
	@mkdir -p $$(@D); rm -f $$@; ar rcs $$@ $$^
$(1)/bin/breakshot-study: $(1)/obj/tools/study/main.o $(1)/lib/libbreakshot_study.a $(1)/lib/libbreakshot_lazy.a | $(1)/lib/$(MEDIA_SO)
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ $$(RPATH_BIN) $$(LEAN_LD) $$(MPI_LIBS) $$(CV_CORE_LIBS) $$(LDLIBS_BASE) -lpthread
# the tests check SHA-256 and the random numbers directly (members without library calls)
$(1)/bin/breakshot-tests: $(1)/lib/libbreakshot_study.a
endef
$(eval $(call study_flavour,$(BUILD)))
$(eval $(call study_flavour,$(BUILD)/asan))
$(eval $(call study_flavour,$(BUILD)/fuzz))
PROGRAMS += $(if $(wildcard tools/study/main.c),breakshot-study)
# ---- end of breakshot-study ----------------------------------------------------------------------

# ---- fuzzing (tests/fuzz/README.md) -------------------------------------------------------------
# $(BUILD)/fuzz: the libraries and harnesses built by clang with libFuzzer's coverage and ASan/UBSan
# (`make fuzz`); the same harness sources are also built by gcc into $(BUILD)/asan with
# tests/fuzz/replay.c as their main(), which `make test` runs over the saved corpus.
FUZZERS      := scene traj streak image study merge
FUZZ_SECONDS ?= 60
FUZZ_RUNS    ?=
$(BUILD)/fuzz/%: CC := clang
$(BUILD)/fuzz/%: CXX := clang++
$(BUILD)/fuzz/%: WERROR :=
$(BUILD)/fuzz/%: OPT := -O1 -g -ffp-contract=off -fno-math-errno
$(BUILD)/fuzz/%: SAN := -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
FUZZ_LINK = -fsanitize=fuzzer,address,undefined
fuzz_libs_scene  = lib/libbreakshot_sim.a lib/libbreakshot_common.a
fuzz_libs_traj   = lib/libbreakshot_common.a
fuzz_libs_streak = lib/libbreakshot_render.a lib/libbreakshot_streak.a lib/libbreakshot_image.a lib/libbreakshot_common.a
fuzz_libs_image  = lib/libbreakshot_image.a lib/libbreakshot_common.a
fuzz_libs_study  = lib/libbreakshot_study.a lib/libbreakshot.a
fuzz_libs_merge  = lib/libbreakshot_study.a lib/libbreakshot.a
fuzz_ldlibs = $(CV_LIBS) $(OIIO_LIBS) $(PKG_LIBS) -lm

define fuzzer
$(BUILD)/fuzz/bin/fuzz-$(1): $(BUILD)/fuzz/obj/tests/fuzz/fuzz_$(1).o $$(addprefix $(BUILD)/fuzz/,$$(fuzz_libs_$(1)))
	@mkdir -p $$(@D)
	clang++ $$^ -o $$@ $(FUZZ_LINK) -Wl,--as-needed $$(fuzz_ldlibs)
$(BUILD)/asan/bin/fuzz-replay-$(1): $(BUILD)/asan/obj/tests/fuzz/replay.o $(BUILD)/asan/obj/tests/fuzz/fuzz_$(1).o $$(addprefix $(BUILD)/asan/,$$(fuzz_libs_$(1)))
	@mkdir -p $$(@D)
	$$(CXX) $$^ -o $$@ -Wl,--as-needed $$(fuzz_ldlibs) $$(LDLIBS_BASE)
endef
$(foreach f,$(FUZZERS),$(eval $(call fuzzer,$(f))))
FUZZ_BINS   := $(addprefix $(BUILD)/fuzz/bin/fuzz-,$(FUZZERS))
REPLAY_BINS := $(addprefix $(BUILD)/asan/bin/fuzz-replay-,$(FUZZERS))

# ---- fault injection (docs/reliability.md, "Fault injection") --------------------------------
# $(BUILD)/fault: the programs built by gcc with ASan/LSan and linked with --wrap for malloc,
# calloc, realloc, strdup and the C++ operator new, so that tests/fault/wrap.cpp can fail the n-th
# allocation our own objects make (BREAKSHOT_FAIL_ALLOC=n). The wrapping is the linker's, so they
# link the sanitized flavour's objects and archives ($(BUILD)/asan, the same flags): no third
# compilation of the tree.
$(BUILD)/fault/%: SAN := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
FAULT_WRAP := -Wl,--as-needed -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup,--wrap=_Znwm,--wrap=_Znam,--wrap=_ZnwmRKSt9nothrow_t,--wrap=_ZnamRKSt9nothrow_t
FAULT_PROGS := breakshot-sim breakshot-render breakshot-streak
# the programs are drivers over the public API: they link libbreakshot_api.a first, as in `build`
$(BUILD)/fault/bin/faulty-sim: $(BUILD)/asan/obj/tools/sim/main.o $(BUILD)/asan/obj/tests/fault/wrap.o $(BUILD)/asan/lib/libbreakshot_api.a $(BUILD)/asan/lib/libbreakshot_sim.a $(BUILD)/asan/lib/libbreakshot_common.a
	@mkdir -p $(@D)
	$(CXX) $^ -o $@ $(FAULT_WRAP) $(LDLIBS_BASE)
$(BUILD)/fault/bin/faulty-render: $(BUILD)/asan/obj/tools/render/main.o $(BUILD)/asan/obj/tests/fault/wrap.o $(BUILD)/asan/lib/libbreakshot_api.a $(BUILD)/asan/lib/libbreakshot_sim.a $(BUILD)/asan/lib/libbreakshot_render.a $(BUILD)/asan/lib/libbreakshot_image.a $(BUILD)/asan/lib/libbreakshot_common.a
	@mkdir -p $(@D)
	$(CXX) $^ -o $@ $(FAULT_WRAP) $(CV_LIBS) $(OIIO_LIBS) $(LDLIBS_BASE)
$(BUILD)/fault/bin/faulty-streak: $(BUILD)/asan/obj/tools/streak/main.o $(BUILD)/asan/obj/tests/fault/wrap.o $(BUILD)/asan/lib/libbreakshot_api.a $(BUILD)/asan/lib/libbreakshot_sim.a $(BUILD)/asan/lib/libbreakshot_render.a $(BUILD)/asan/lib/libbreakshot_streak.a $(BUILD)/asan/lib/libbreakshot_image.a $(BUILD)/asan/lib/libbreakshot_common.a
	@mkdir -p $(@D)
	$(CXX) $^ -o $@ $(FAULT_WRAP) $(CV_LIBS) $(OIIO_LIBS) $(LDLIBS_BASE)
# breakshot-study under the same injection (its allocation sweeps and the full-disk merge of run.sh)
$(BUILD)/fault/bin/faulty-study: $(BUILD)/asan/obj/tools/study/main.o $(BUILD)/asan/obj/tests/fault/wrap.o $(BUILD)/asan/lib/libbreakshot_study.a $(BUILD)/asan/lib/libbreakshot.a
	@mkdir -p $(@D)
	$(CXX) $^ -o $@ $(FAULT_WRAP) $(MPI_LIBS) $(CV_LIBS) $(OIIO_LIBS) $(LDLIBS_BASE) -lpthread
FAULT_BINS := $(BUILD)/fault/bin/faulty-sim $(BUILD)/fault/bin/faulty-render $(BUILD)/fault/bin/faulty-streak \
              $(BUILD)/fault/bin/faulty-study

.PHONY: all help deps build asan check-layers check-clang test test-release test-asan test-install test-python test-fuzz-corpus test-fault \
        test-lane-release test-lane-asan \
        fuzz fuzz-build demo bench sweep tradeoffs pockets pooltool-breaks streak-accuracy verifier-scan mutants clean install \
        uninstall tradeoffs-sensor camera-pictures
all: build

help:
	@echo "make deps    install the Debian packages the project needs (idempotent; needs root)"
	@echo "make deps-optional  also python3-torch, for the DataLoader test (328 MB installed)"
	@echo "make build   build the programs into $(BUILD)/bin"
	@echo "make test    install what is missing, check-clang, build, run every test (optimised and sanitized),"
	@echo "             replay the fuzz corpus under ASan/UBSan, inject allocation and write failures"
	@echo "make check-layers  prove that a backward include fails to build (each layer's include paths;"
	@echo "             run by make test)"
	@echo "make check-clang  every C/C++ source through clang -fsyntax-only with the warnings and -Werror"
	@echo "             (run by make test; WERROR= builds without -Werror)"
	@echo "make fuzz    run every libFuzzer harness for FUZZ_SECONDS s each (default 60; FUZZ_RUNS=N: N inputs"
	@echo "             each instead; FUZZERS=\"scene traj\": only those); new coverage"
	@echo "             is merged into tests/fuzz/corpus/, findings are kept minimised there"
	@echo "make demo    install what is missing, build, simulate and render the default scenes into $(OUT)/"
	@echo "make bench   run the benchmarks; figures go to docs/benchmarks.md"
	@echo "             (BENCH_ONLY=sweep: only the library-against-programs sweep, spliced in;"
	@echo "             BENCH_ONLY=study: only the breakshot-study section, BENCH_STUDY_JOBS=...;"
	@echo "             BENCH_ONLY=streak: only bench-streak, the analysis with its read)"
	@echo "make sweep   render a scene at several shutter times, verify the streaks, plot them (a study:"
	@echo "             breakshot-study; SCENE=... SHUTTERS=\"0.1 0.25 ...\" OUT=..., SPP, THREADS)"
	@echo "make tradeoffs  measure speed against accuracy into docs/tradeoffs.md"
	@echo "make pockets measure pocket acceptance against the geometry and TP 3.5/3.6 into docs/pockets.md"
	@echo "make pooltool-breaks POOLTOOL=DIR  the break in Breakshot and pooltool on the same racks (docs/pockets.md)"
	@echo "make install install programs, libbreakshot, its header, breakshot.pc and man pages"
	@echo "             (PREFIX=/usr/local DESTDIR=); make uninstall removes them"
	@echo "make test-install  install into a temporary prefix, build and run examples/ against it"
	@echo "make streak-accuracy  measure the streak verifier's accuracy into docs/streak-accuracy.md"
	@echo "make verifier-scan    false fails and sigma calibration on correct renders into docs/verifier-scan.md"
	@echo "make mutants the mutation pass: every mutant of tools/scripts/mutants.txt against the release suite"
	@echo "             (MUTANTS=1,5,7 for a subset; long: see docs/reliability.md)"
	@echo "make test-python   the Python package's pytest suite (PYTHON=$(PYTHON), needs numpy, cffi, pytest)"
	@echo "make test-pip      pip install ./python into a fresh venv of PYTHON, the pytest suite there"
	@echo "make tradeoffs-sensor  only its section (e): streak error against sensor noise and JPEG quality"
	@echo "make camera-pictures   the pictures of docs/camera.md (docs/camera/*.png) and its table"
	@echo "make clean   remove $(BUILD)/ and $(OUT)/"

deps:
	@bash tools/scripts/deps.sh $(DEB_PKGS)

.PHONY: deps-optional
deps-optional: deps
	@bash tools/scripts/deps.sh $(OPTIONAL_DEB_PKGS)

MANPAGES := $(addprefix $(BUILD)/man/,$(addsuffix .1,$(PROGRAMS)))
LIBS_OUT := $(BUILD)/lib/libbreakshot.a $(BUILD)/lib/libbreakshot.so.$(VERSION) $(BUILD)/lib/$(MEDIA_SO)
build: $(addprefix $(BUILD)/bin/,$(PROGRAMS) $(BENCHES)) $(LIBS_OUT) $(BUILD)/breakshot.pc $(MANPAGES)

asan: $(addprefix $(BUILD)/asan/bin/,$(PROGRAMS) breakshot-tests) $(REPLAY_BINS)

# The tests find the programs through BREAKSHOT_BIN and the scenes relative to the top folder.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Two stages, each keeping both cores busy (docs/reliability.md, "The time of make test"): the
# checks and the three builds under one -j; then two lanes at once, each a Criterion suite (two
# workers) followed by serial phases: the optimised suite, test-install, the pytest suite in a
# fresh venv (test-pip, the suite test-python runs, on the ctypes backend) and one import and
# render of the build tree's package on the cffi backend (what test-python adds); the sanitized suite, the fuzz corpus, the fault injection. -Otarget
# prints each lane's output whole, when it ends.
test: deps
	@$(MAKE) --no-print-directory -j$(JOBS) check-layers check-clang build $(BUILD)/bin/breakshot-tests asan $(FAULT_BINS)
	@$(MAKE) --no-print-directory -j2 -Otarget test-lane-release test-lane-asan
test-lane-release:
	@$(MAKE) --no-print-directory test-release
	@$(MAKE) --no-print-directory test-install
	@$(MAKE) --no-print-directory test-pip
	@PYTHONPATH=$(CURDIR)/$(BUILD)/python PYTHONDONTWRITEBYTECODE=1 BREAKSHOT_FFI=cffi $(PYTHON) -c 'import os, breakshot; \
	  assert breakshot.BACKEND == "cffi", breakshot.BACKEND; \
	  assert os.path.dirname(os.path.realpath(breakshot.LIBRARY_PATH)) == os.path.realpath("$(BUILD)/lib"), breakshot.LIBRARY_PATH; \
	  rgb, cov = breakshot.render(breakshot.Scene.from_yaml("camera: {width: 8, height: 6, spp: 1}\nballs: [{number: 0, at: [0, 0]}]\n")); \
	  assert rgb.shape == (6, 8, 3) and cov.shape == (6, 8, 1); print("test-python: the package of the build tree renders through cffi")'
test-lane-asan:
	@$(MAKE) --no-print-directory test-asan
	@$(MAKE) --no-print-directory test-fuzz-corpus
	@$(FAULT_RUN)

# Every C and C++ source of the tree (library, programs, study, tests, fuzz and fault harnesses,
# benchmarks, examples) through clang's front end with the build's warnings and -Werror, no objects
# (-fsyntax-only).  C: the build's $(WARN) without -Wdouble-promotion, which clang (unlike gcc)
# raises on every use of C's float-typed NAN and INFINITY macros as a double, an exact conversion;
# gcc's build keeps it.  The Embree peer (bench/peer/) is outside the build and not checked.
CHECK_SRC   = $(filter-out bench/peer/%,$(patsubst ./%,%,$(shell find . \( -path ./$(BUILD) -o -path ./$(OUT) \
                -o -path ./.git \) -prune -o \( -name '*.c' -o -name '*.cpp' \) -print)))
CLANG_CWARN := $(filter-out -Wdouble-promotion,$(WARN)) -Werror
CLANG_SYS    = $(PKG_CFLAGS) $(patsubst -I%,-isystem %,$(MPI_CFLAGS))
# the folders of the sources, each checked with its own layer's include paths (as the build does)
CHECK_DIRS   = $(sort $(patsubst %/,%,$(dir $(CHECK_SRC))))
in_dir       = $(foreach f,$(2),$(if $(filter $(1)/,$(dir $(f))),$(f)))
check-clang:
	@echo "clang -fsyntax-only -Werror over $(words $(CHECK_SRC)) C and C++ sources, each with its layer's include paths"
	@set -e; $(foreach d,$(CHECK_DIRS),\
	  printf '%s\n' $(filter %.c,$(call in_dir,$(d),$(CHECK_SRC))) | xargs -r -P$(JOBS) -n1 clang -std=c17 -fsyntax-only \
	    $(CLANG_CWARN) $(DEFS) $(LIBFLAGS) -fopenmp $(INCS_$(d)) $(CLANG_SYS); \
	  printf '%s\n' $(filter %.cpp,$(call in_dir,$(d),$(CHECK_SRC))) | xargs -r -P$(JOBS) -n1 clang++ -std=c++17 -fsyntax-only \
	    $(CXXWARN) -Werror $(DEFS) $(LIBFLAGS) -fopenmp $(INCS_$(d)) $(OIIO_CFLAGS) $(CV_CFLAGS);)

# The layers hold (README, "Layout"): for each LAYER:FORBIDDEN:PERMITTED below, a probe file that
# includes FORBIDDEN (a header of the tree, of a layer LAYER may not see) must fail to compile with
# LAYER's include paths, for that header not being found, and one that includes PERMITTED must
# compile.  Also: every folder with C or C++ sources has its layer's paths (INCS_folder), and no
# source reaches around them with an #include "../...".  Cheap (a front-end run per probe).
LAYER_PROBES := common:sim.h:scene.h common:render.h:vec.h common:streak.h:shutter.h \
                common:api_internal.h:breakshot/breakshot.h \
                sim:render.h:sim.h sim:streak.h:internal.h sim:api_internal.h:traj.h sim:study.h:breakshot/breakshot.h \
                render:sim.h:rt.h render:streak.h:sensor.h render:api_internal.h:breakshot/breakshot.h \
                streak:render.h:streak.h streak:sim.h:camera.h streak:api_internal.h:breakshot/breakshot.h \
                lib:study.h:api_internal.h lib/media:sim.h:media.h lib/media:streak.h:video.h \
                tools/sim:sim.h:breakshot/breakshot.h tools/sim:api_internal.h:fileio.h \
                tools/render:rt.h:breakshot/breakshot.h tools/render:render.h:number.h \
                tools/streak:streak.h:preload.h tools/streak:api_internal.h:breakshot/breakshot.h \
                tools/study:sim.h:study.h tools/study:api_internal.h:scene.h tools/study:streak.h:breakshot/breakshot.h \
                bench:api_internal.h:streak.h bench:study.h:sim.h \
                examples:scene.h:breakshot/breakshot.h
LAYER_DIR     = $(BUILD)/layers
probe_field   = $(word $(2),$(subst :, ,$(1)))
probe_name    = $(LAYER_DIR)/$(subst /,_,$(1))--$(subst /,_,$(2)).c
define layer_probe
printf '#include "%s"\n' '$(2)' > $(call probe_name,$(1),$(2)); \
if [ -z "$$(find . -path ./$(BUILD) -prune -o -path '*/$(2)' -print -quit)" ]; then \
  echo "check-layers: $(2) is no header of the tree: the probe of $(1)/ proves nothing"; fail=1; \
elif $(CC) -std=c17 -fsyntax-only $(DEFS) $(INCS_$(1)) $(PKG_CFLAGS) $(call probe_name,$(1),$(2)) 2>$(call probe_name,$(1),$(2)).log; then \
  echo "check-layers: a file in $(1)/ can include $(2), which its layer may not see"; fail=1; \
elif ! grep -q '$(2): No such file' $(call probe_name,$(1),$(2)).log; then \
  echo "check-layers: the probe of $(1)/ including $(2) failed for another reason:"; cat $(call probe_name,$(1),$(2)).log; fail=1; \
fi; \
printf '#include "%s"\n' '$(3)' > $(call probe_name,$(1),$(3)); \
$(CC) -std=c17 -fsyntax-only $(DEFS) $(INCS_$(1)) $(PKG_CFLAGS) $(call probe_name,$(1),$(3)) || \
  { echo "check-layers: a file in $(1)/ cannot include $(3), which its layer may see"; fail=1; };
endef
check-layers:
	@rm -rf $(LAYER_DIR) && mkdir -p $(LAYER_DIR)
	@fail=0; \
	$(foreach p,$(LAYER_PROBES),$(call layer_probe,$(call probe_field,$(p),1),$(call probe_field,$(p),2),$(call probe_field,$(p),3))) \
	$(foreach d,$(filter-out bench/peer,$(CHECK_DIRS)),$(if $(filter undefined,$(origin INCS_$(d))),\
	  echo "check-layers: $(d)/ has sources but no layer (INCS_$(d) in the Makefile)"; fail=1;)) \
	if grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[^"]*\.\./' $(filter-out bench/peer/%,$(CHECK_SRC)) \
	    $(shell find . \( -path ./$(BUILD) -o -path ./.git -o -path ./bench/peer \) -prune -o -name '*.h' -print); then \
	  echo "check-layers: the includes above reach around the layers' include paths"; fail=1; fi; \
	[ $$fail -eq 0 ] && echo "check-layers: $(words $(LAYER_PROBES)) backward includes fail to build, each layer's own compile; $(words $(filter-out bench/peer,$(CHECK_DIRS))) source folders each have a layer"

test-release: build $(BUILD)/bin/breakshot-tests
	BREAKSHOT_BIN=$(CURDIR)/$(BUILD)/bin BREAKSHOT_TOP=$(CURDIR) $(BUILD)/bin/breakshot-tests

# Every process the sanitized tests start (each Criterion worker, each program a test runs) writes
# its sanitizer reports, leaks included, to a file in SANLOG; a report fails the run even when the
# test that caused it passed, since Criterion does not look at a worker's exit status after its
# test has ended. The runner process itself is not leak-checked (see tests/main.c).
SANLOG := $(CURDIR)/$(BUILD)/asan/sanitizer-logs
test-asan: asan
	@rm -rf $(SANLOG) && mkdir -p $(SANLOG)
	@echo "ASAN_OPTIONS=detect_leaks=1:log_path=$(SANLOG)/report $(BUILD)/asan/bin/breakshot-tests"
	@ASAN_OPTIONS=detect_leaks=1:log_path=$(SANLOG)/report UBSAN_OPTIONS=print_stacktrace=1 \
	BREAKSHOT_BIN=$(CURDIR)/$(BUILD)/asan/bin BREAKSHOT_TOP=$(CURDIR) BREAKSHOT_ASAN=1 \
	  $(BUILD)/asan/bin/breakshot-tests; status=$$?; \
	if [ -n "$$(ls -A $(SANLOG))" ]; then cat $(SANLOG)/*; \
	  echo "test-asan: the sanitizers reported the errors above (files in $(SANLOG))" >&2; exit 1; fi; \
	exit $$status

# Every saved fuzz input (tests/fuzz/corpus/NAME/) through its harness, built by gcc with ASan/UBSan
# and leak checking; tests/fuzz/lsan.supp holds the two upstream leaks that are suppressed.
test-fuzz-corpus: $(REPLAY_BINS)
	@for f in $(FUZZERS); do \
	  echo "replay tests/fuzz/corpus/$$f"; \
	  ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/fuzz/lsan.supp:print_suppressions=0 \
	    $(BUILD)/asan/bin/fuzz-replay-$$f tests/fuzz/corpus/$$f || exit 1; \
	done

# The n-th allocation fails, n = 1, 2, ... over a scene load with a simulation, with a render and
# with a streak analysis; then every output type is written onto a full file system (a 4 KiB
# tmpfs, or a file size limit): docs/reliability.md, "Fault injection".
FAULT_RUN = bash tests/fault/run.sh $(BUILD)/fault/bin $(BUILD)/bin
test-fault: $(FAULT_BINS) build
	@$(FAULT_RUN)

fuzz-build: $(FUZZ_BINS)

fuzz: deps
	@$(MAKE) --no-print-directory -j$(JOBS) fuzz-build
	@FUZZ_RUNS=$(FUZZ_RUNS) bash tests/fuzz/run.sh $(BUILD)/fuzz "$(FUZZERS)" $(FUZZ_SECONDS)

demo: deps
	@$(MAKE) --no-print-directory -j$(JOBS) build
	@bash tools/scripts/demo.sh $(BUILD)/bin $(OUT)

bench: deps
	@bash tools/scripts/deps.sh $(BENCH_DEB_PKGS)
	@$(MAKE) --no-print-directory -j$(JOBS) build $(BUILD)/bin/peer-embree
	@PYTHON=$(PYTHON) bash tools/scripts/bench.sh $(BUILD)/bin docs/benchmarks.md

# The benchmark's Embree peer: a program of its own over Debian's Embree 3, outside the build.
$(BUILD)/bin/peer-embree: bench/peer/embree_seed.c
	@mkdir -p $(@D)
	$(CC) -std=c17 -O2 -Wall -Wextra -fopenmp $< -o $@ -lembree3 -lm

SCENE    ?= scenes/seed-motion-blur.yaml
SHUTTERS ?= 0.1 0.25 0.5 0.75 1.5
sweep: deps
	@$(MAKE) --no-print-directory build
	@bash tools/scripts/sweep.sh $(BUILD)/bin $(SCENE) $(OUT)/sweep "$(SHUTTERS)"

tradeoffs: deps
	@$(MAKE) --no-print-directory build
	@bash tools/scripts/tradeoffs.sh $(BUILD)/bin docs/tradeoffs.md
	@bash tools/scripts/tradeoffs-sensor.sh $(BUILD)/bin docs/tradeoffs.md

tradeoffs-sensor: deps
	@$(MAKE) --no-print-directory build
	@bash tools/scripts/tradeoffs-sensor.sh $(BUILD)/bin docs/tradeoffs.md

camera-pictures: deps
	@$(MAKE) --no-print-directory build
	@bash tools/scripts/camera-study.sh $(BUILD)/bin docs/camera

pockets: deps
	@$(MAKE) --no-print-directory build
	@bash tools/scripts/pockets.sh $(BUILD)/bin docs/pockets.md

# The break in Breakshot and in pooltool on the same racks (docs/pockets.md, "The break against
# pooltool"): POOLTOOL is a checkout of github.com/ekiefl/pooltool; PT_BREAKS racks are drawn,
# pooltool runs them for PT_SECONDS of wall time; then make pockets puts the table in the doc.
POOLTOOL   ?=
PT_BREAKS  ?= 4000
PT_SECONDS ?= 900
pooltool-breaks: deps
	@bash tools/scripts/deps.sh $(BENCH_DEB_PKGS)
	@test -n "$(POOLTOOL)" && test -d "$(POOLTOOL)/pooltool" || { echo "make pooltool-breaks: set POOLTOOL to a pooltool checkout (the folder holding pooltool/)" >&2; exit 2; }
	@$(MAKE) --no-print-directory build
	@mkdir -p $(BUILD)/pooltool docs/pockets
	@$(BUILD)/bin/bench-pockets breaks $(PT_BREAKS) $(BUILD)/pooltool/racks.txt
	@/usr/bin/python3 tools/scripts/pooltool-breaks.py "$(POOLTOOL)" $(BUILD)/pooltool/racks.txt $(PT_SECONDS) docs/pockets/pooltool-breaks.md
	@bash tools/scripts/pockets.sh $(BUILD)/bin docs/pockets.md
streak-accuracy: deps
	@$(MAKE) --no-print-directory build
	@bash tools/scripts/streak-accuracy.sh $(BUILD)/bin docs/streak-accuracy.md
verifier-scan: deps
	@$(MAKE) --no-print-directory build
	@PYTHON=$(PYTHON) bash tools/scripts/verifier-scan.sh $(BUILD)/bin docs/verifier-scan.md

# Not part of `make test`: it rebuilds and runs the release suite once per mutant, in a scratch
# copy of the tree (tools/scripts/mutants.sh).
mutants: deps
	@bash tools/scripts/mutants.sh

clean:
	rm -rf $(BUILD) $(OUT)

# ---- installation ----------------------------------------------------------------------------
PREFIX  ?= /usr/local
DESTDIR ?=
BINDIR  := $(PREFIX)/bin
LIBDIR  := $(PREFIX)/lib
INCDIR  := $(PREFIX)/include
MAN1DIR := $(PREFIX)/share/man/man1
PCDIR   := $(LIBDIR)/pkgconfig

# Man pages (section 1) from each program's --help, so that they say the same words.
$(BUILD)/man/%.1: $(BUILD)/bin/% tools/scripts/man.sh
	@mkdir -p $(@D)
	bash tools/scripts/man.sh $< $(VERSION) > $@.tmp && mv $@.tmp $@

# pkg-config file for the installed copy; PREFIX is written into it at build time.
$(BUILD)/breakshot.pc: lib/breakshot.pc.in Makefile
	@mkdir -p $(@D)
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCDIR@|$(INCDIR)|' \
	    -e 's|@VERSION@|$(VERSION)|' $< > $@
.PHONY: $(BUILD)/breakshot.pc

INSTALLED := $(addprefix $(BINDIR)/,$(PROGRAMS)) $(INCDIR)/breakshot/breakshot.h $(LIBDIR)/libbreakshot.a \
             $(LIBDIR)/libbreakshot.so.$(VERSION) $(LIBDIR)/$(SONAME) $(LIBDIR)/libbreakshot.so $(LIBDIR)/$(MEDIA_SO) \
             $(PCDIR)/breakshot.pc $(addprefix $(MAN1DIR)/,$(addsuffix .1,$(PROGRAMS)))

install: build
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCDIR)/breakshot $(DESTDIR)$(MAN1DIR) $(DESTDIR)$(PCDIR)
	install -m 755 $(addprefix $(BUILD)/bin/,$(PROGRAMS)) $(DESTDIR)$(BINDIR)/
	install -m 644 include/breakshot/breakshot.h $(DESTDIR)$(INCDIR)/breakshot/
	install -m 644 $(BUILD)/lib/libbreakshot.a $(DESTDIR)$(LIBDIR)/
	install -m 755 $(BUILD)/lib/libbreakshot.so.$(VERSION) $(BUILD)/lib/$(MEDIA_SO) $(DESTDIR)$(LIBDIR)/
	ln -sf libbreakshot.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libbreakshot.so
	install -m 644 $(BUILD)/breakshot.pc $(DESTDIR)$(PCDIR)/
	install -m 644 $(MANPAGES) $(DESTDIR)$(MAN1DIR)/
	@$(MAKE) --no-print-directory install-python

uninstall:
	rm -f $(addprefix $(DESTDIR),$(INSTALLED))
	-rmdir $(DESTDIR)$(INCDIR)/breakshot 2>/dev/null

# Install into a temporary prefix, build examples/ against that copy only (pkg-config), run it
# and compare its verdicts with breakshot-streak's (tools/scripts/test-install.sh).
test-install: build
	@bash tools/scripts/test-install.sh $(CURDIR) $(BUILD)

# ---- the Python package (PYTHON=, test-python, install-python) --------------------------------
include python/python.mk

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
