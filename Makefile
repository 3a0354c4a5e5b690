# facecap: the two commands of the README's Quick start, and the ones developers use.
#   make demo    set up, build (Release) and run facecap demo
#   make test    set up, build with tests and run them all
#   make bench   set up, build and run the benchmarks
#   make format  reformat the sources; make format-check fails on any difference

BUILD_DIR ?= build
ASAN_BUILD_DIR ?= build-asan
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
SOURCES = $(shell find src bench \( -name '*.h' -o -name '*.cc' \) -type f)

.PHONY: all deps configure build demo test bench asan-test format format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DFACECAP_BUILD_TESTS=ON -DFACECAP_BUILD_BENCH=ON $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	./$(BUILD_DIR)/facecap demo

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

bench: build
	cmake --build $(BUILD_DIR) --target run_benchmarks

# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer (CI runs this). Line tables
# only (-g1): reports still name file and line, and the build takes less time. -O2 as the release
# build: at -O1 an out-of-line copy of Eigen's aligned_malloc took the plain-malloc path while the
# inlined aligned_free took the handmade one, and AddressSanitizer stopped on that mismatch.
asan-test: deps
	@cmake -S . -B $(ASAN_BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
	  -DFACECAP_BUILD_TESTS=ON -DFACECAP_BUILD_BENCH=OFF -DFACECAP_SANITIZE=ON >/dev/null
	@cmake --build $(ASAN_BUILD_DIR) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir $(ASAN_BUILD_DIR) --output-on-failure -j $(JOBS) -LE slow

format:
	@clang-format -i $(SOURCES)

format-check:
	@clang-format --dry-run --Werror $(SOURCES)

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR)
