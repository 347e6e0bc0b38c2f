# Quick start: `make render` renders data/default.json; `make test` runs the test suite.
# Both install missing Debian packages first (scripts/install-deps.sh) and build Release.
# `make test` also runs a short fuzz of every parser (build-fuzz) and the whole test suite again
# (device and window tests included) under AddressSanitizer + UndefinedBehaviorSanitizer
# (build-asan); `make fuzz` fuzzes longer (FUZZ_SECONDS per target); `make test-repeat N=10`
# runs `make test` in N fresh clones at paths of different lengths (MODE=stages: only the
# window tests under the sanitizers, N rounds) and prints how many passed. docs/reliability.md.
BUILD ?= build
BUILD_ASAN ?= build-asan
BUILD_FUZZ ?= build-fuzz
JOBS ?= 2
FUZZ_SECONDS ?= 120
N ?= 10
MODE ?= clones

.PHONY: all deps configure build python-venv render test test-main test-fuzz test-asan test-repeat fuzz-build asan-build fuzz clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

render: build
	@mkdir -p out
	@$(BUILD)/bin/blobcast render data/default.json -o out/default.png -o out/default.exr

test: test-main test-fuzz test-asan

# The Python package's tests (ctest's python_package) run in this virtual environment: Debian's
# interpreter with its numpy and pytest (scripts/install-deps.sh), nothing from the network.
python-venv: deps
	@[ -x $(BUILD)/python-venv/bin/python ] || /usr/bin/python3 -m venv --system-site-packages $(BUILD)/python-venv

test-main: build python-venv
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The parsers' libFuzzer targets (clang): a few seconds of fuzzing each, and the seed corpus
# and regression inputs replayed.
fuzz-build: deps
	@cmake -S . -B $(BUILD_FUZZ) -DBLOBCAST_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ >/dev/null
	@cmake --build $(BUILD_FUZZ) -j $(JOBS)

test-fuzz: fuzz-build
	@cd $(BUILD_FUZZ) && ctest --output-on-failure -j $(JOBS)

# Everything under ASan + UBSan, the device tests too; any report fails (docs/reliability.md).
# ASAN_CTEST_ARGS passes more ctest options, e.g. ASAN_CTEST_ARGS="-E SingleNode".
asan-build: deps
	@cmake -S . -B $(BUILD_ASAN) -DCMAKE_BUILD_TYPE=Debug -DBLOBCAST_SANITIZE=ON >/dev/null
	@cmake --build $(BUILD_ASAN) -j $(JOBS)

test-asan: asan-build
	@cd $(BUILD_ASAN) && ctest --output-on-failure -j $(JOBS) $(ASAN_CTEST_ARGS)

# The stages that once flaked, N times: fresh clones (MODE=clones) or the sanitized window
# tests in build-asan (MODE=stages); prints "N of M passed".
test-repeat: deps
	@if [ "$(MODE)" = stages ]; then $(MAKE) --no-print-directory asan-build; fi
	@MODE=$(MODE) JOBS=$(JOBS) BUILD_ASAN=$(BUILD_ASAN) bash scripts/test-repeat.sh $(N)

fuzz: fuzz-build
	@BUILD=$(BUILD) BUILD_FUZZ=$(BUILD_FUZZ) FUZZ_SECONDS=$(FUZZ_SECONDS) JOBS=$(JOBS) bash scripts/fuzz.sh

clean:
	rm -rf $(BUILD) $(BUILD_ASAN) $(BUILD_FUZZ) out
