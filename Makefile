# Quick start: `make render` renders data/default.json; `make test` runs the test suite.
# Both install missing Debian packages first (scripts/install-deps.sh) and build Release.
BUILD ?= build
JOBS ?= 2

.PHONY: all deps configure build render test clean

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

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) out
