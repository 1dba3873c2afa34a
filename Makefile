# dobshape: the top-level driver. CMake builds (Release, in build/); Make runs the
# generators, renders the figures and checks the ledger.
#
#   make figures   build, run every generator, render every figure, print the ledger
#   make test      the whole test: the Catch2 suite (make unit), the ledger (make check) and
#                  the rendered walkthrough (make docs-check)
#   make unit      build and run the Catch2 suite through CTest
#   make check     write build/ledger.json and build/ledger.md; fail on an unexpected verdict
#   make bench     run the benchmarks, write build/bench.json
#   make deps      install the Debian packages (apt-get)
#   make test-slow the slow sweeps (Catch2 tag [.slow])

BUILD   ?= build
JOBS    ?= 2
CMAKE   ?= cmake
CMAKE_FLAGS ?=
ifeq ($(CI),true)
CMAKE_FLAGS += -DDOBSHAPE_WERROR=ON
endif

# Ninja (Debian ninja-build, installed by .ci/deps.sh) schedules the units of every target
# together: a generator's units compile while the library's last ones do, where CMake's
# Makefiles build one target after the other (README "Build times"). Unix Makefiles without it.
# A build tree keeps the generator it was configured with.
GENERATOR ?= $(if $(shell command -v ninja 2>/dev/null),Ninja,Unix Makefiles)

BIN     := $(BUILD)/bin
DATA    := $(BUILD)/data
CLAIMS  := $(BUILD)/claims
FIGDIR  := $(BUILD)/figures

# Every paper_repro/gen_*.cpp is a generator; it writes data under $(DATA) and its ledger
# rows to $(CLAIMS)/<name>.json. Every figures/<fig>.gp renders $(FIGDIR)/<fig>.png/.pdf.
# The longest-running generators first (gen_fig9 ~20 s, gen_disturbance_sweep ~10 s, then 6-7 s
# each), so that the two at a time end together instead of gen_fig9 running alone at the end.
GEN_LONG   := gen_fig9 gen_disturbance_sweep gen_reconstructed gen_fig6 gen_hypotheses gen_consistency
GEN_ALL    := $(notdir $(basename $(wildcard paper_repro/gen_*.cpp)))
GENERATORS := $(filter $(GEN_ALL),$(GEN_LONG)) $(filter-out $(GEN_LONG),$(GEN_ALL))
GEN_STAMPS := $(addprefix $(CLAIMS)/,$(addsuffix .json,$(GENERATORS)))
FIG_SCRIPTS := $(filter-out figures/style.gp,$(wildcard figures/*.gp))
FIG_NAMES  := $(notdir $(basename $(FIG_SCRIPTS)))
FIG_PNG    := $(addprefix $(FIGDIR)/,$(addsuffix .png,$(FIG_NAMES)))
FIG_PDF    := $(addprefix $(FIGDIR)/,$(addsuffix .pdf,$(FIG_NAMES)))

# What each command builds (CMake targets): make figures and make check only the library, the
# case study, the generators and the ledger; the tests, the benchmarks and the CLI are built by
# the commands that use them (make unit, make bench). make build builds everything.
FIGURE_TARGETS := figure_programs  # CMake: every generator and the ledger (one target, see CMakeLists.txt)
UNIT_TARGETS   := dobshape_tests dobshape_cli
BENCH_TARGETS  := dobshape_bench dobshape_cli

.DELETE_ON_ERROR:
.PHONY: all deps build build-figures build-unit unit test test-slow generators figures check bench clean

all: figures

deps:
	@.ci/deps.sh

$(BUILD)/CMakeCache.txt:
	@.ci/deps.sh --check || .ci/deps.sh
	$(CMAKE) -S . -B $(BUILD) -G "$(GENERATOR)" -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: $(BUILD)/CMakeCache.txt
	@.ci/deps.sh --check || .ci/deps.sh
	$(CMAKE) --build $(BUILD) -j$(JOBS)

build-figures: $(BUILD)/CMakeCache.txt
	@.ci/deps.sh --check || .ci/deps.sh
	$(CMAKE) --build $(BUILD) -j$(JOBS) --target $(FIGURE_TARGETS)

build-unit: $(BUILD)/CMakeCache.txt
	@.ci/deps.sh --check || .ci/deps.sh
	$(CMAKE) --build $(BUILD) -j$(JOBS) --target $(UNIT_TARGETS)

unit: build-unit
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The README's test command (and CI's): unit tests, then the reproduction checks (a broken
# invariant or an unexpected verdict fails), then the walkthrough as a reader sees it (a
# missing figure or an untypeset equation fails). Sequential on purpose: each step's output
# is easier to read alone, and check/docs share the generators' outputs.
test:
	$(MAKE) --no-print-directory unit
	$(MAKE) --no-print-directory check
	$(MAKE) --no-print-directory docs-check

test-slow: build-unit
	$(BIN)/dobshape_tests "[.slow]"

# A generator's rows depend on its binary (rebuilt by CMake only when its sources change).
$(CLAIMS)/%.json: $(BIN)/% | $(DATA) $(CLAIMS)
	$(BIN)/$* --data $(DATA) --claims $@

$(FIGDIR)/%.png: figures/%.gp figures/style.gp $(GEN_STAMPS) | $(FIGDIR)
	gnuplot -c $< $(DATA) $@

$(FIGDIR)/%.pdf: figures/%.gp figures/style.gp $(GEN_STAMPS) | $(FIGDIR)
	gnuplot -c $< $(DATA) $@

$(DATA) $(CLAIMS) $(FIGDIR):
	mkdir -p $@


# The generators are independent programs (each writes its own files under $(DATA) and its
# own $(CLAIMS)/<name>.json, none reads another's), and so are the gnuplot scripts: both run
# $(JOBS) at a time.
generators: build-figures
	$(MAKE) --no-print-directory -j$(JOBS) $(GEN_STAMPS)

figures: generators
	$(MAKE) --no-print-directory -j$(JOBS) $(FIG_PNG) $(FIG_PDF)
	$(BIN)/ledger --claims $(CLAIMS) --out $(BUILD) --no-fail

check: generators
	$(BIN)/ledger --claims $(CLAIMS) --out $(BUILD)

bench: $(BUILD)/CMakeCache.txt
	@.ci/deps.sh --check || .ci/deps.sh
	$(CMAKE) --build $(BUILD) -j$(JOBS) --target $(BENCH_TARGETS)
	$(BIN)/dobshape_bench --out $(BUILD)/bench.json

clean:
	rm -rf $(BUILD)

# --- docs: the walkthrough ---
# make docs        the Doxygen walkthrough: build/docs/html/index.html (warnings are errors).
#                  Pages: docs/pages/*.md, expanded by docs/build_pages.py (ledger tables, boxes
#                  and numbers from build/ledger.json and build/data, figures from build/figures,
#                  the side tree in reading order through a generated layout file; it fails on a
#                  "not reproduced" row without a reason); block diagrams by graphviz (\dot);
#                  MathJax from libjs-mathjax, linked into the html folder so the pages work offline.
# make docs-check  renders the pages in headless Chromium (Debian package chromium; part of
#                  make test), screenshots every page whole (its height measured in Chromium) into
#                  build/docs/screenshots, and fails if a figure is missing or an equation is not typeset.
DOCS     := $(BUILD)/docs
MATHJAX  ?= /usr/share/javascript/mathjax
CHROMIUM ?= chromium
.PHONY: docs docs-check

docs: figures
	rm -rf $(DOCS)/pages $(DOCS)/html
	mkdir -p $(DOCS)/pages
	doxygen -l $(DOCS)/pages/DoxygenLayout.default.xml >/dev/null
	python3 docs/build_pages.py --pages docs/pages --ledger $(BUILD)/ledger.json --figures $(FIGDIR) --data $(DATA) \
	  --out $(DOCS)/pages --layout-in $(DOCS)/pages/DoxygenLayout.default.xml
	( cat docs/Doxyfile; \
	  echo "OUTPUT_DIRECTORY = $(DOCS)"; \
	  echo "INPUT = $(DOCS)/pages src paper_repro/lib"; \
	  echo "USE_MDFILE_AS_MAINPAGE = $(DOCS)/pages/index.md"; \
	  echo "LAYOUT_FILE = $(DOCS)/pages/DoxygenLayout.xml"; \
	  echo "IMAGE_PATH = $(FIGDIR)" ) | doxygen -
	@test -f $(MATHJAX)/MathJax.js || { echo "docs: $(MATHJAX)/MathJax.js missing (apt-get install libjs-mathjax)"; exit 1; }
	ln -sfn $(MATHJAX) $(DOCS)/html/mathjax
	@echo "docs: wrote $(DOCS)/html/index.html"

# make readme: regenerate the headline (from build/ledger.json) and the summary table in README.md
# (committed on purpose: the README shows them); make readme-check fails when either is out of date.
.PHONY: readme readme-check
readme: docs
	python3 docs/update_readme.py --ledger $(BUILD)/ledger.json --summary $(DOCS)/pages/summary.md.txt --readme README.md

readme-check: docs
	python3 docs/update_readme.py --ledger $(BUILD)/ledger.json --summary $(DOCS)/pages/summary.md.txt --readme README.md --check

docs-check: docs
	python3 docs/check_docs.py --html $(DOCS)/html --pages $(DOCS)/pages --shots $(DOCS)/screenshots --chromium $(CHROMIUM)

# --- sanitizers ---------------------------------------------------------------------
# make sanitize: the test suite under AddressSanitizer + UndefinedBehaviorSanitizer.
# -O1 -g1 instead of RelWithDebInfo's -O2 -g: the usual ASan setting (readable stacks, line
# tables only), and it roughly halves the compile time of the Eigen-heavy sources.
# UBSan findings are fatal (-fno-sanitize-recover=all in CMakeLists.txt), so a finding fails
# its test.
ASAN_BUILD ?= build-asan
.PHONY: sanitize
sanitize:
	$(CMAKE) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
	    -DDOBSHAPE_SANITIZE=ON $(CMAKE_FLAGS)
	$(CMAKE) --build $(ASAN_BUILD) -j$(JOBS) --target dobshape_tests dobshape_cli
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS)
# --- end sanitizers -----------------------------------------------------------------

# --- install check --------------------------------------------------------------------
# make install-check: `cmake --install` into $(BUILD)/install-check, then the installed CLI runs
# --help and `design paper_repro/paper_spec.json` from there (CTest test install_check, also
# part of make test).
.PHONY: install-check
install-check: build-unit
	ctest --test-dir $(BUILD) --output-on-failure -R '^install_check$$'
# --- end install check ----------------------------------------------------------------
