# bluedart — top-level entry points. `make demo` and `make test` are the README quick start.
BUILD ?= build
JOBS ?= 2

.PHONY: all deps configure build test demo bench clean

all: build

VALIDATOR := tests/gltf_validator

deps:
	@bash scripts/install-deps.sh
	@# Khronos glTF validator for the .glb writer test, pinned by its package-lock; reinstalled
	@# only when the lock is newer than what npm last installed.
	@if [ ! -f $(VALIDATOR)/node_modules/.package-lock.json ] || \
	    [ $(VALIDATOR)/package-lock.json -nt $(VALIDATOR)/node_modules/.package-lock.json ]; then \
	  npm ci --prefix $(VALIDATOR) --no-audit --no-fund --loglevel=error >/dev/null; \
	fi

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

demo: build
	$(BUILD)/client/bluedart sample builtin:holed_box -n 2000 -o demo.ply
	@echo "wrote demo.ply (about 2000 blue-noise samples, within 1%, of a box with a square hole)"

bench: build
	$(BUILD)/bench/bluedart_bench

clean:
	rm -rf $(BUILD)
