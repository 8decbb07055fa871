# Makefile - sisr: libsisr.a, the sisrz/unsisrz command line, tests and tools (GNU make).
#
#   make              libsisr.a libsisr.so sisrz unsisrz sisr-analyze (installs missing Debian packages
#                     first, as root)
#   make test         everything, then tests/run.sh (V=1 shows all test output)
#   make blender-addon  build/sisr_io.zip, the Blender add-on with the Python package
#   make demo         round trip of corpus/bvh/*.bvh, or DEMO=path.bvh, with an error table
#   make check-decoder  the decoder alone (lib/common, bvh writer, decompress, archive
#                     reading) must link without FFTW, BLAS or ZSTD_compress
#   make corpus       regenerate corpus/bvh with tools/gen_clips
#   make install PREFIX=/usr/local DESTDIR=    make uninstall    make clean
#                     (libsisr.a and libsisr.so, the headers, sisr.pc, the programs, the
#                     man pages, the Python package)
# Settings live in config.mk.  CI=true (or WERROR=1) adds -Werror.

include config.mk

# The library, by dependency (README "Layout"): lib/common (container framing, the range
# decoder, integer and token models, predictors, branch state, dictionary images, model
# reconstruction, jobs), lib/bvh (the BVH reader and writer), lib/decompress, lib/compress,
# lib/dictbuilder (training) and lib/archive.  Sources are picked up by wildcard: a new file
# is built without editing here.
LIB_DIRS = common bvh decompress compress dictbuilder archive
LIB_SRC := $(sort $(foreach d,$(LIB_DIRS),$(wildcard lib/$(d)/*.c)))
LIB_OBJ := $(LIB_SRC:%.c=$(BUILD)/%.o)
LIB_INCS = $(addprefix -Ilib/,$(LIB_DIRS))
$(BUILD)/lib/%.o: INCS += $(LIB_INCS)
# The same objects go into libsisr.a and libsisr.so: position-independent, and only what
# include/sisr.h and sisr_experimental.h mark SISR_API is exported from the shared library.
$(BUILD)/lib/%.o: LIB_CFLAGS = -fPIC -fvisibility=hidden
# The decoder-only library: what reading a file needs, nothing of the encoder.
DEC_SRC := $(sort $(wildcard lib/common/*.c lib/decompress/*.c)) lib/bvh/bvh_write.c \
	lib/archive/archive_index.c lib/archive/archive_read.c lib/archive/one_clip.c \
	lib/archive/motion_decode.c lib/archive/player.c lib/bvh/bvh_read.c lib/bvh/motion.c \
	lib/bvh/units.c lib/bvh/kinematics.c lib/bvh/pose.c
DEC_OBJ := $(DEC_SRC:%.c=$(BUILD)/%.o)

# The programs: programs/common (what several tools share), programs/sisrz,
# programs/analyze, programs/bench.
PROG_COMMON_SRC := $(sort $(wildcard programs/common/*.c))
PROG_COMMON_OBJ := $(PROG_COMMON_SRC:%.c=$(BUILD)/%.o)
# Programs see only the public headers (include/: sisr.h, sisr_experimental.h) and their own.
$(BUILD)/programs/%.o: INCS += -Iprograms/common
CLI_SRC := $(sort $(wildcard programs/sisrz/*.c))
CLI_OBJ := $(CLI_SRC:%.c=$(BUILD)/%.o) $(PROG_COMMON_OBJ)

DEPS_STAMP := $(BUILD)/.deps-ok

# pkg-config is asked once, on first use (in a recipe, i.e. after tools/deps.sh has run).
PKG_CFLAGS = $(eval PKG_CFLAGS := $$(shell $(PKG_CONFIG) --cflags $(PKGS) $(LA_PKGS)))$(PKG_CFLAGS)
PKG_LIBS = $(eval PKG_LIBS := $$(shell $(PKG_CONFIG) --libs $(PKGS)))$(PKG_LIBS)
LA_LIBS = $(eval LA_LIBS := $$(shell $(PKG_CONFIG) --libs $(LA_PKGS)))$(LA_LIBS)

BASE_CFLAGS = $(CSTD) $(OPT) $(WARN) $(WERROR_FLAG) $(FP)
ALL_CFLAGS = $(BASE_CFLAGS) $(LIB_CFLAGS) $(INCS) $(PKG_CFLAGS) $(CPPFLAGS) $(CFLAGS)
ALL_LIBS = $(LDFLAGS) $(PKG_LIBS) -lm -pthread $(LDLIBS)

VERSION = $(shell sed -n 's/^\#define SISR_VERSION_STRING "\(.*\)"/\1/p' include/sisr.h)
VERSION_MAJOR = $(word 1,$(subst ., ,$(VERSION)))
VERSION_MINOR = $(word 2,$(subst ., ,$(VERSION)))
# libsisr.so's soname changes whenever the ABI may: while the major version is 0 with each
# minor version (public structs such as sisr_info grow between 0.x releases), from 1.0 with
# the major version.  The file is libsisr.so.VERSION, with the soname and libsisr.so as links.
SONAME = libsisr.so.$(if $(filter 0,$(VERSION_MAJOR)),0.$(VERSION_MINOR),$(VERSION_MAJOR))
SOFILE = libsisr.so.$(VERSION)

.SUFFIXES:
.DELETE_ON_ERROR:
.PHONY: all test demo install uninstall clean check-decoder corpus deps test-env test-clients builtin-dict bench asan ubsan tsan fuzz blender-addon

all: libsisr.a libsisr.so sisrz unsisrz sisr-analyze

deps: $(DEPS_STAMP)
$(DEPS_STAMP): tools/deps.sh
	@sh tools/deps.sh $@

$(BUILD)/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(DEPFLAGS) -c $< -o $@

libsisr.a: $(LIB_OBJ)
	@rm -f $@
	$(AR) $(ARFLAGS) $@ $^

# The shared library (the Python package loads it): the codec's objects with FFTW and zstd;
# -z defs makes a missing dependency a link error here rather than a load error later.
$(SOFILE): $(LIB_OBJ)
	$(CC) -shared -Wl,-soname,$(SONAME) -Wl,-z,defs $(CFLAGS) -o $@ $^ $(ALL_LIBS)

libsisr.so: $(SOFILE)
	ln -sf $(SOFILE) $(SONAME)
	ln -sf $(SOFILE) $@

sisrz: $(CLI_OBJ) libsisr.a
	$(CC) $(ALL_CFLAGS) -o $@ $(CLI_OBJ) libsisr.a $(ALL_LIBS)

# One binary: it picks its behaviour from argv[0].
unsisrz: sisrz
	ln -sf sisrz $@

# ---------------------------------------------------------------- sisr-analyze
# programs/analyze: action analysis with the representation (issue 7), its own binary.
# Everything but the main goes into a library the unit tests link too.
ANALYZE_SRC := $(sort $(wildcard programs/analyze/*.c))
ANALYZE_MAIN := $(BUILD)/programs/analyze/sisr_analyze.o
ANALYZE_LIB_OBJ := $(filter-out $(ANALYZE_MAIN),$(ANALYZE_SRC:%.c=$(BUILD)/%.o)) $(PROG_COMMON_OBJ)
ANALYZE_LIB = $(BUILD)/libsisranalyze.a

$(ANALYZE_LIB): $(ANALYZE_LIB_OBJ)
	@rm -f $@
	$(AR) $(ARFLAGS) $@ $^

sisr-analyze: $(ANALYZE_MAIN) $(ANALYZE_LIB) libsisr.a
	$(CC) $(ALL_CFLAGS) -o $@ $(ANALYZE_MAIN) $(ANALYZE_LIB) libsisr.a $(ALL_LIBS) $(LA_LIBS)

# ---------------------------------------------------------------- benchmark harness
# programs/bench: the codecs behind one interface (bench.h), the metrics, and sisr-bench
# (issue 4); bench/ keeps the scripts and the results.  Everything but sisr_bench.c goes into
# a library the unit tests link too (with programs/common's SVG writer for the plots).
BENCH_SRC := $(sort $(wildcard programs/bench/*.c))
BENCH_MAIN := $(BUILD)/programs/bench/sisr_bench.o
BENCH_LIB_OBJ := $(filter-out $(BENCH_MAIN),$(BENCH_SRC:%.c=$(BUILD)/%.o)) $(BUILD)/programs/common/svgplot.o
BENCH_LIB = $(BUILD)/libsisrbench.a
BENCH_LIBS = $(shell $(PKG_CONFIG) --libs liblzma zlib) -lzfp $(LA_LIBS)

$(BENCH_LIB): $(BENCH_LIB_OBJ)
	@rm -f $@
	$(AR) $(ARFLAGS) $@ $^

# ---- ACL baseline (issue 15) -----------------------------------------------------------
# programs/bench/codec_acl.cpp (C++17, C entry points) against ACL 2.1.0 and rtm, header-only,
# built in place from $(SHARED)/third_party (never copied into the project), and only when
# both are found: without them sisr-bench builds as before (sisr_bench.c and pose_time.c
# refer to the ACL codecs weakly).  The object takes a while to compile (ACL's headers: 17 s
# on one core here); `make test` does not list it, tests/cli/test_bench_acl.sh makes it (and
# sisr-bench) when the headers are there and it is stale.  The sisr-bench rule below links
# $(BENCH_ACL_OBJ) and $(BENCH_ACL_LIBS), empty without ACL.
SHARED ?= ../shared
ACL_DIR = $(SHARED)/third_party/acl-2.1.0
RTM_DIR = $(SHARED)/third_party/rtm
ifneq ($(wildcard $(ACL_DIR)/includes/acl/compression/compress.h),)
ifneq ($(wildcard $(RTM_DIR)/includes/rtm/qvvf.h),)
BENCH_ACL_OBJ = $(BUILD)/programs/bench/codec_acl.o
BENCH_ACL_LIBS = -lstdc++
endif
endif
ACL_CXXFLAGS = -std=c++17 -O3 -DNDEBUG -Wall -Wextra -Iinclude -Iprograms/bench \
	-isystem $(ACL_DIR)/includes -isystem $(RTM_DIR)/includes

$(BUILD)/programs/bench/codec_acl.o: programs/bench/codec_acl.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(ACL_CXXFLAGS) $(CPPFLAGS) $(CXXFLAGS) $(DEPFLAGS) -c $< -o $@

-include $(BUILD)/programs/bench/codec_acl.d
# ---- end of the ACL baseline ------------------------------------------------------------

sisr-bench: $(BENCH_MAIN) $(BENCH_ACL_OBJ) $(BENCH_LIB) libsisr.a
	$(CC) $(ALL_CFLAGS) -o $@ $(BENCH_MAIN) $(BENCH_ACL_OBJ) $(BENCH_LIB) libsisr.a $(ALL_LIBS) \
	    $(BENCH_LIBS) $(BENCH_ACL_LIBS)

# make bench: every codec on ../shared/corpus (corpus/bvh when it is absent), results in
# bench/results/ (report.md, results.csv, plot-*.svg).  BENCH_POINTS settings per codec;
# BENCH_CODECS=sisr,wavelet,acl (a comma-separated list) runs only those codecs.
BENCH_POINTS ?= 8
BENCH_CODECS ?=
bench: sisr-bench
	sh tools/bench.sh $(SHARED_CORPUS) bench/results $(BENCH_POINTS) $(BENCH_CODECS)

# ---------------------------------------------------------------- sanitizers
# make asan / make ubsan: the whole test suite on a copy of the tree built with
# AddressSanitizer (leaks included) or UndefinedBehaviorSanitizer, every finding fatal.
SAN_asan = -fsanitize=address -fno-omit-frame-pointer
SAN_ubsan = -fsanitize=undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
asan ubsan: | $(DEPS_STAMP)
	rm -rf $(BUILD)/$@-tree && mkdir -p $(BUILD)/$@-tree
	git ls-files -z | xargs -0 cp --parents -t $(BUILD)/$@-tree
	cd $(BUILD)/$@-tree && SISR_SANITIZED=$@ SISR_TEST_TIMEOUT=600 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	    SISR_SHARED_CORPUS=$(abspath $(SHARED_CORPUS)) $(MAKE) test CFLAGS='-g $(SAN_$@)' LDFLAGS='$(SAN_$@)'

# make tsan: the tests that run threads (tools/tsan.sh says which) built with ThreadSanitizer
# in a copy of the tree, every race fatal.
TSAN_TESTS = tests/lib/archive/test_player.c tests/lib/archive/test_archive.c
tsan: | $(DEPS_STAMP)
	rm -rf $(BUILD)/tsan-tree && mkdir -p $(BUILD)/tsan-tree
	git ls-files -z | xargs -0 cp --parents -t $(BUILD)/tsan-tree
	for f in $(TSAN_TESTS) tools/tsan.sh; do cp --parents $$f $(BUILD)/tsan-tree; done
	sh tools/tsan.sh $(BUILD)/tsan-tree $(TSAN_TESTS)

# ---------------------------------------------------------------- fuzzing
# make fuzz FUZZ_SECONDS=N: each libFuzzer target of fuzz/ (clang, installed when missing,
# with ASan and UBSan) for N seconds from its seeds, with the magics, section types and BVH
# keywords as a dictionary; FUZZ_RUNS=N runs each for N executions instead.  A crash is saved
# as fuzz/crashes/TARGET-*, which `make test` then replays forever
# (tests/cli/test_fuzz_replay.sh).  The corpora grow in build/fuzz/.  The targets that read
# .sisr or .sisd bytes get fuzz/crc_repair.c, a custom mutator that puts the CRCs right after
# each mutation (without it nearly every input dies at the first checksum).  One process per
# target: on the 2-core machine a second worker would take the core the build and tests need.
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?=
FUZZ_TARGETS = bvh container decode roundtrip archive dict
FUZZ_CRC_TARGETS = container decode archive dict
FUZZ_FLAGS = -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -DSISR_LIBFUZZER
FUZZ_LIMIT = $(if $(FUZZ_RUNS),-runs=$(FUZZ_RUNS),-max_total_time=$(FUZZ_SECONDS))
fuzz: | $(DEPS_STAMP)
	@command -v clang >/dev/null 2>&1 || { [ "$$(id -u)" = 0 ] && apt-get install -y --no-install-recommends clang; } || \
	    { echo "fuzz: clang is needed (apt-get install clang)"; exit 1; }
	@mkdir -p $(BUILD)/fuzz
	@for t in $(FUZZ_TARGETS); do \
	    echo "fuzz: building $$t"; \
	    extra=; case " $(FUZZ_CRC_TARGETS) " in *" $$t "*) extra=fuzz/crc_repair.c;; esac; \
	    clang $(CSTD) $(FUZZ_FLAGS) $(FP) $(INCS) $(LIB_INCS) -Ifuzz $(PKG_CFLAGS) fuzz/fuzz_$$t.c $$extra $(LIB_SRC) \
	        -o $(BUILD)/fuzz/fuzz_$$t $(ALL_LIBS) || exit 1; \
	done
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p $(BUILD)/fuzz/corpus_$$t; \
	    echo "fuzz: $$t, $(FUZZ_LIMIT)"; \
	    $(BUILD)/fuzz/fuzz_$$t $(FUZZ_LIMIT) -dict=fuzz/sisr.dict -rss_limit_mb=2048 \
	        -artifact_prefix=fuzz/crashes/$$t- $(BUILD)/fuzz/corpus_$$t fuzz/seeds/$$t 2>&1 | \
	        grep -E "^(Done|==|SUMMARY|artifact_prefix)|Test unit written|#[0-9]+.*DONE" || true; \
	done

# ---------------------------------------------------------------- the built-in dictionary
# Regenerates lib/common/dict_builtin.c (committed) from the CMU clips of ../shared/corpus.  A
# new dictionary has a new ID: files made with the old built-in one then need it as -D.
SHARED_CORPUS ?= ../shared/corpus
builtin-dict: sisrz
	sh tools/builtin_dict.sh ./sisrz $(SHARED_CORPUS) lib/common/dict_builtin.c
	$(MAKE) all

# ---------------------------------------------------------------- decoder without encoder
# The decoder-only library links with zstd (its decompressor: the skeleton text) and libm
# alone, and uses no encoder symbol of zstd's; tests/cli/decoder_only.sh checks its undefined
# symbols (nm -u) and runs the program linked from it.
DEC_LIBS = $(LDFLAGS) $(shell $(PKG_CONFIG) --libs libzstd) -lm -pthread $(LDLIBS)

check-decoder: $(BUILD)/decoder_only
	@if nm -u $(BUILD)/libsisr_dec.a | grep -E 'fftw|cblas|LAPACK|ZSTD_compress|ZSTD_createCCtx'; then \
	    echo "check-decoder: the decoder-only library needs an encoder symbol (above)"; exit 1; fi
	@echo "check-decoder: $(BUILD)/decoder_only links against $(words $(DEC_OBJ)) of \
	$(words $(LIB_OBJ)) library objects, with zstd and libm only (left out: \
	$(notdir $(filter-out $(DEC_OBJ),$(LIB_OBJ))))"

$(BUILD)/libsisr_dec.a: $(DEC_OBJ)
	@rm -f $@
	$(AR) $(ARFLAGS) $@ $^

$(BUILD)/decoder_only: $(BUILD)/tests/decoder_only.o $(BUILD)/libsisr_dec.a
	$(CC) $(ALL_CFLAGS) -o $@ $< $(BUILD)/libsisr_dec.a $(DEC_LIBS)

# ---------------------------------------------------------------- the web (issue 19)
# make web: web/sisr.wasm, the decoder-only sources above (with zstd's decompressor built from
# Debian's source package) for wasm32-wasi, by web/build.sh (README "On the web").
# make test-web: tests/web/run.sh (node: the wasm decoder against unsisrz, SISRLoader against
# three.js's BVHLoader; headless Chromium: the player page), installing three from npm into
# web/node_modules and Debian's chromium when root.  `make test` runs it when node is there.
.PHONY: web test-web
web: web/sisr.wasm
web/sisr.wasm: web/build.sh web/src/sisr_web.c web/compat/pthread.h $(DEC_SRC) include/sisr.h \
		$(wildcard lib/*/*.h) | $(DEPS_STAMP)
	sh web/build.sh $(BUILD) $(DEC_SRC)

test-web: all web
	@SISRZ=$(abspath sisrz) SISR_BUILD='$(BUILD)' bash tests/web/run.sh

# ---------------------------------------------------------------- experiments
# make experiments: the research and development tools of tools/ (paper_repro: the paper's
# Tables 1 and 2; sparse_experiment: model + residual against the predictive coder;
# segment_dump: the segmentation of BVH files; svgplot_demo: the plot writer), built as the
# tests are (they may use the library's internal headers); tests/cli/test_experiments.sh
# keeps them building and running.
EXPERIMENTS = paper_repro sparse_experiment segment_dump svgplot_demo
.PHONY: experiments
experiments: $(EXPERIMENTS:%=$(BUILD)/tools/%)
$(BUILD)/tools/%: tools/%.c libsisr.a $(BENCH_LIB) | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(LIB_INCS) -Iprograms/common $(DEPFLAGS) -o $@ $< $(BUILD)/programs/common/svgplot.o \
	    libsisr.a $(ALL_LIBS) $(LA_LIBS)

# ---------------------------------------------------------------- standalone tools
# Neither uses the library (bvhcmp is the independent checker), nor the packages.

$(BUILD)/bvhcmp: tests/bvhcmp.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(CPPFLAGS) $(CFLAGS) $(DEPFLAGS) -o $@ $< $(LDFLAGS) -lm

$(BUILD)/gen_clips: tools/gen_clips.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(CPPFLAGS) $(CFLAGS) $(DEPFLAGS) -o $@ $< $(LDFLAGS) -lm

corpus: $(BUILD)/gen_clips
	$(BUILD)/gen_clips corpus/bvh

# ---------------------------------------------------------------- tests and demo

# What tests/run.sh needs to build the test programs of tests/lib and tests/programs (also
# printed by `make -s test-env`).
TEST_ENV = SISR_CC='$(CC)' SISR_CFLAGS='$(ALL_CFLAGS) $(LIB_INCS) -Iprograms/common -Iprograms/bench -Iprograms/analyze' \
	SISR_LDLIBS='$(ANALYZE_LIB) $(BENCH_LIB) libsisr.a $(ALL_LIBS) $(BENCH_LIBS)' SISR_BUILD='$(BUILD)' \
	SISR_DECODER_ONLY='$(BUILD)/decoder_only'

# With node on the machine the web build is tested too (tests/cli/test_web.sh), so it is made
# first; not in the sanitizer runs, where it would check nothing instrumented, nor without
# root when the wasm tools are missing (the test then SKIPs and says so).
WEB_CAN_BUILD := $(shell [ "$$(id -u)" = 0 ] || [ -f /usr/lib/wasm32-wasi/libc.a ] && echo yes)
WEB ?= $(if $(SISR_SANITIZED),,$(if $(shell command -v node 2>/dev/null),$(if $(WEB_CAN_BUILD),web)))
test: all check-decoder $(BUILD)/bvhcmp $(BENCH_LIB) $(ANALYZE_LIB) $(WEB)
	@$(TEST_ENV) V='$(V)' bash tests/run.sh

# Decoded files in real readers: Blender's BVH importer and three.js's BVHLoader (installed if
# missing, as root), against the corpus clips; not part of `make test`.  See tests/clients/README.md.
# Then the Blender add-on, installed from its zip (tests/clients/addon.sh).
test-clients: all blender-addon
	@SISR_BUILD='$(BUILD)' V='$(V)' bash tests/clients/run.sh; a=$$?; \
	    SISR_BUILD='$(BUILD)' bash tests/clients/addon.sh && exit $$a

test-env: $(BENCH_LIB) $(ANALYZE_LIB) | $(DEPS_STAMP)
	@echo "export $(TEST_ENV)"

demo: all $(BUILD)/bvhcmp
	@BVHCMP='$(BUILD)/bvhcmp' bash tools/demo.sh $(DEMO)

# ---------------------------------------------------------------- install

# The Python package (python/sisr) goes where Debian's python3 looks for PREFIX's packages:
# PREFIX/lib/python3.X/dist-packages (on sys.path for /usr/local and /usr).  It loads the
# installed libsisr.so by its soname.  (pip install ./python is the other way: README.)
PYTHON_VERSION = $(shell /usr/bin/python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || echo 3)
PYTHONDIR ?= $(PREFIX)/lib/python$(PYTHON_VERSION)/dist-packages
PY_FILES = $(wildcard python/sisr/*.py) python/sisr/py.typed

$(BUILD)/sisr.pc: sisr.pc.in include/sisr.h
	@mkdir -p $(@D)
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@LIBDIR@|$(LIBDIR)|g' \
	    -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|g' -e 's|@VERSION@|$(VERSION)|g' \
	    -e 's|@PKGS@|$(PKGS)|g' sisr.pc.in > $@

# The .pc embeds PREFIX: regenerate it on every install.
.PHONY: $(BUILD)/sisr.pc

install: all $(BUILD)/sisr.pc
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCLUDEDIR) \
	    $(DESTDIR)$(PKGCONFIGDIR) $(DESTDIR)$(MANDIR)/man1
	$(INSTALL) -m 755 sisrz $(DESTDIR)$(BINDIR)/sisrz
	$(INSTALL) -m 755 sisr-analyze $(DESTDIR)$(BINDIR)/sisr-analyze
	$(INSTALL) -m 644 programs/analyze/sisr-analyze.1 $(DESTDIR)$(MANDIR)/man1/sisr-analyze.1
	ln -sf sisrz $(DESTDIR)$(BINDIR)/unsisrz
	$(INSTALL) -m 644 libsisr.a $(DESTDIR)$(LIBDIR)/libsisr.a
	$(INSTALL) -m 755 $(SOFILE) $(DESTDIR)$(LIBDIR)/$(SOFILE)
	ln -sf $(SOFILE) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libsisr.so
	$(INSTALL) -d $(DESTDIR)$(PYTHONDIR)/sisr
	$(INSTALL) -m 644 $(PY_FILES) $(DESTDIR)$(PYTHONDIR)/sisr/
	@if [ -z "$(DESTDIR)" ] && [ "$$(id -u)" = 0 ] && command -v ldconfig > /dev/null; then ldconfig; fi
	@echo "install: the Python package is in $(PYTHONDIR)/sisr (import sisr; it loads $(SONAME) through the dynamic loader's path, or SISR_LIBRARY=$(LIBDIR)/$(SONAME))"
	$(INSTALL) -m 644 include/sisr.h $(DESTDIR)$(INCLUDEDIR)/sisr.h
	$(INSTALL) -m 644 include/sisr_experimental.h $(DESTDIR)$(INCLUDEDIR)/sisr_experimental.h
	$(INSTALL) -m 644 $(BUILD)/sisr.pc $(DESTDIR)$(PKGCONFIGDIR)/sisr.pc
	@if [ -f programs/sisrz/sisrz.1 ]; then \
	    echo "$(INSTALL) -m 644 programs/sisrz/sisrz.1 $(DESTDIR)$(MANDIR)/man1/sisrz.1"; \
	    $(INSTALL) -m 644 programs/sisrz/sisrz.1 $(DESTDIR)$(MANDIR)/man1/sisrz.1 && \
	    echo '.so man1/sisrz.1' > $(DESTDIR)$(MANDIR)/man1/unsisrz.1; \
	else echo "install: programs/sisrz/sisrz.1 not found, no man page installed"; fi

# make blender-addon: $(BUILD)/sisr_io.zip, the Blender add-on (blender/sisr_io) with the
# Python package and libsisr.so inside it, for Preferences > Add-ons > Install (README
# "Blender").  It runs on the machine it was built for (the library is this machine's).
ADDON_ZIP = $(BUILD)/sisr_io.zip
.PHONY: blender-addon
blender-addon: $(ADDON_ZIP)
$(ADDON_ZIP): blender/sisr_io/__init__.py $(PY_FILES) libsisr.so
	rm -rf $(BUILD)/addon && mkdir -p $(BUILD)/addon/sisr_io/sisr
	cp blender/sisr_io/__init__.py $(BUILD)/addon/sisr_io/
	cp $(PY_FILES) $(SOFILE) $(BUILD)/addon/sisr_io/sisr/
	rm -f $@ && cd $(BUILD)/addon && python3 -m zipfile -c $(abspath $@) sisr_io

uninstall:
	rm -rf $(DESTDIR)$(PYTHONDIR)/sisr
	rm -f $(DESTDIR)$(BINDIR)/sisrz $(DESTDIR)$(BINDIR)/unsisrz $(DESTDIR)$(BINDIR)/sisr-analyze \
	    $(DESTDIR)$(MANDIR)/man1/sisr-analyze.1 \
	    $(DESTDIR)$(LIBDIR)/libsisr.a $(DESTDIR)$(LIBDIR)/$(SOFILE) $(DESTDIR)$(LIBDIR)/$(SONAME) \
	    $(DESTDIR)$(LIBDIR)/libsisr.so $(DESTDIR)$(INCLUDEDIR)/sisr.h $(DESTDIR)$(INCLUDEDIR)/sisr_experimental.h \
	    $(DESTDIR)$(PKGCONFIGDIR)/sisr.pc \
	    $(DESTDIR)$(MANDIR)/man1/sisrz.1 $(DESTDIR)$(MANDIR)/man1/unsisrz.1

clean:
	rm -rf $(BUILD) libsisr.a libsisr.so libsisr.so.* sisrz unsisrz sisr-bench sisr-analyze web/sisr.wasm \
	    python/build python/sisr.egg-info

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d) $(ANALYZE_SRC:%.c=$(BUILD)/%.d) $(BENCH_SRC:%.c=$(BUILD)/%.d) \
	$(BUILD)/tests/decoder_only.d \
	$(BUILD)/bvhcmp.d $(BUILD)/gen_clips.d
