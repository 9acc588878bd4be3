# Thin wrapper: `make test` and `make report` work from a fresh clone on Debian 12 (as root they
# install missing packages; otherwise they print the apt-get command and stop).
BUILD ?= build
TIER ?= quick
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test test-asan report bench clean

all: build

deps:
	@./scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1500

# The input fuzz test (issue 8) once more under AddressSanitizer + UBSan: bad scenes must end in a
# clear error, never in a memory error that a Release build happens to survive.
test-asan: deps
	@cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DHB_SANITIZE=ON $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD)-asan -j $(JOBS) --target hydrobench test_robustness
	@cd $(BUILD)-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
		ctest --output-on-failure -j $(JOBS) -L robustness --timeout 1500

report: build
	@./scripts/report.sh $(BUILD) $(TIER) $(JOBS)

bench: build
	@mkdir -p reports/bench
	@$(BUILD)/bench --benchmark_out=reports/bench/bench.json --benchmark_out_format=json --benchmark_counters_tabular=true

clean:
	rm -rf $(BUILD) $(BUILD)-asan
