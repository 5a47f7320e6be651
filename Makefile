# bluedart — top-level entry points. `make demo` and `make test` are the README quick start.
BUILD ?= build
JOBS ?= 2

.PHONY: all deps configure build test demo bench format-check clean

all: build

# npm packages, each folder pinned by its package-lock.json and reinstalled only when the lock is
# newer than what npm last installed: the Khronos glTF validator (tests), the page's bundler,
# three.js and YAML parser (server build), puppeteer-core, redocly and ajv (tests/web). No
# browser is downloaded: the page test drives Debian's chromium.
NPM_DIRS := tests/gltf_validator server/page tests/web

deps:
	@bash scripts/install-deps.sh
	@for dir in $(NPM_DIRS); do \
	  if [ ! -f $$dir/node_modules/.package-lock.json ] || \
	      [ $$dir/package-lock.json -nt $$dir/node_modules/.package-lock.json ]; then \
	    PUPPETEER_SKIP_DOWNLOAD=1 npm ci --prefix $$dir --no-audit --no-fund --loglevel=error >/dev/null || exit 1; \
	  fi; \
	done

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# The demo installs and builds only what the CLI needs (core, proto, the client library: no
# test, benchmark or server compile unit, no npm package); `make test` builds everything.
demo:
	@bash scripts/install-deps.sh --demo
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS) --target bluedart
	$(BUILD)/client/bluedart sample builtin:holed_box -n 2000 -o demo.ply
	@echo "wrote demo.ply (about 2000 blue-noise samples, within 1%, of a box with a square hole)"

bench: build
	$(BUILD)/bench/bluedart_bench

# The layout of every tracked C++ file against .clang-format (Debian's clang-format 14).
format-check:
	@bash scripts/check-format.sh

clean:
	rm -rf $(BUILD)
