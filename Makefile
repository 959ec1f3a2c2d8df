# Two commands: `make run` starts the app, `make test` passes the tests.
# Both install what is missing (scripts/install-deps.sh) and are idempotent.

BUILD_DIR ?= build
ASAN_DIR  ?= build-asan
JOBS      ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build run test test-asan bench format clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)
	@if [ -f scripts/build-wasm.sh ]; then bash scripts/build-wasm.sh $(BUILD_DIR)/wasm; fi
	@if [ -f scripts/build-web.sh ]; then bash scripts/build-web.sh $(BUILD_DIR)/web $(BUILD_DIR)/wasm; fi

run: build
	@bash scripts/run.sh $(BUILD_DIR)

test: build
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (every
# module but interpret, whose libtorch is not built with the sanitizers).
test-asan: deps
	@cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Debug -DMANNEQUIN_SANITIZE=ON -DMANNEQUIN_WITH_TORCH=OFF > /dev/null
	@cmake --build $(ASAN_DIR) -j $(JOBS)
	@ctest --test-dir $(ASAN_DIR) --output-on-failure -j $(JOBS) -L unit

bench: build
	@bash scripts/bench.sh $(BUILD_DIR)

format:
	@find apps include src tests bench -name '*.h' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR)
