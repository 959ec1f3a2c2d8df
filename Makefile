# Two commands: `make run` starts the app, `make test` passes the tests.
# Both install what is missing (scripts/install-deps.sh) and are idempotent.

BUILD_DIR ?= build
ASAN_DIR  ?= build-asan
FUZZ_DIR  ?= build-fuzz
FUZZ_SECONDS ?= 600
JOBS      ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build run test test-asan fuzz bench format clean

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
	@$(MAKE) --no-print-directory test-asan

# The unit and API tests (server in-process, `mannequin serve`, the
# bad-input suite) under AddressSanitizer + UndefinedBehaviorSanitizer. Our
# code is instrumented (the test files themselves with ASan only, which
# makes the build a few minutes shorter; tests/CMakeLists.txt); libtorch is
# Debian's build and is not, so a fault inside it is not caught, but
# everything we hand it and get back is.
SANITIZER_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
                UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
                LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0
test-asan: deps
	@cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Sanitize -DMANNEQUIN_SANITIZE=ON -DMANNEQUIN_BUILD_BENCH=OFF > /dev/null
	@cmake --build $(ASAN_DIR) -j $(JOBS)
	@$(SANITIZER_ENV) ctest --test-dir $(ASAN_DIR) --output-on-failure -j $(JOBS) -L 'unit|api'

# Each libFuzzer target (tests/fuzz) for FUZZ_SECONDS (docs/fuzzing.md),
# built with clang into FUZZ_DIR; e.g. make fuzz FUZZ_SECONDS=60.
fuzz:
	@bash scripts/install-deps.sh --fuzz
	@CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=Debug -DMANNEQUIN_FUZZ=ON > /dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS)
	@bash scripts/fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS)

bench: build
	@bash scripts/bench.sh $(BUILD_DIR)

format:
	@find apps include src tests bench -name '*.h' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) $(FUZZ_DIR)
