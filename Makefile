# Thin wrapper around CMake. `make demo` and `make test` are the two commands of the README.
BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps configure build python demo test test-asan fuzz fuzz-deps bench clean

all: build

deps:
	@./tools/setup/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD_DIR).configure.log 2>&1 \
	  || (cat $(BUILD_DIR).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# Only the Python module (README "Python"): $(BUILD_DIR)/python/bodyfit, PYTHONPATH=$(BUILD_DIR)/python.
python: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target bodyfit_python

# Runs the main job on bundled data.
demo: build
	@mkdir -p $(BUILD_DIR)/demo
	$(BUILD_DIR)/app/bodyfit model-info
	$(BUILD_DIR)/app/bodyfit pose --preset arms-down --out $(BUILD_DIR)/demo/arms_down.obj
	$(BUILD_DIR)/app/bodyfit fit --image assets/samples/000000000785.jpg \
	  --keypoints assets/samples/000000000785_keypoints.json --out $(BUILD_DIR)/demo
	$(BUILD_DIR)/app/bodyfit view $(BUILD_DIR)/demo
	@echo "demo outputs in $(BUILD_DIR)/demo/ (open $(BUILD_DIR)/demo/view.html in a browser)"

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (RelWithDebInfo, build-asan/).
# Without the tools, but with the two tool libraries that tests/train and tests/motion test
# (CMakeLists.txt), so every test of `make test` runs here too.
test-asan: deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBODYFIT_SANITIZE=ON -DBODYFIT_BUILD_TOOLS=OFF \
	  > build-asan.configure.log 2>&1 || (cat build-asan.configure.log; exit 1)
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

# libFuzzer targets (fuzz/) built with clang into build-fuzz/, each run for FUZZ_SECONDS on a copy of
# its seed corpus fuzz/corpus/<name>/ (new inputs go to build-fuzz/corpus/, crashes to
# build-fuzz/artifacts/). Not part of `make test`. Installs clang on first use (fuzz-deps).
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= keypoints init_params bvh body_model pose_ndf smpl_npz gmm asf_amc deepmimic fit_item
FUZZ_CXX ?= clang++-14
FUZZ_CC ?= clang-14

fuzz-deps: deps
	@./tools/setup/install-deps.sh --fuzz

fuzz: fuzz-deps
	@CC=$(FUZZ_CC) CXX=$(FUZZ_CXX) cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBODYFIT_FUZZ=ON \
	  -DBODYFIT_BUILD_TESTS=OFF -DBODYFIT_BUILD_TOOLS=OFF > build-fuzz.configure.log 2>&1 \
	  || (cat build-fuzz.configure.log; exit 1)
	@cmake --build build-fuzz -j $(JOBS) --target bodyfit_fuzzers
	@mkdir -p build-fuzz/artifacts
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p build-fuzz/corpus/$$t; \
	  case $$t in body_model|pose_ndf|gmm) max_len=32768;; *) max_len=8192;; esac; \
	  echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  build-fuzz/fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
	    -max_len=$$max_len -print_final_stats=1 \
	    -artifact_prefix=build-fuzz/artifacts/$$t- build-fuzz/corpus/$$t fuzz/corpus/$$t > build-fuzz/$$t.log 2>&1 \
	    || { tail -n 60 build-fuzz/$$t.log; echo "fuzz: $$t FAILED (input in build-fuzz/artifacts/)"; exit 1; }; \
	  grep -E "^(Done|stat::number_of_executed_units|stat::peak_rss_mb)" build-fuzz/$$t.log; \
	done

bench: build
	$(BUILD_DIR)/tools/bench/model_bench

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR).configure.log build-asan build-asan.configure.log build-fuzz build-fuzz.configure.log
