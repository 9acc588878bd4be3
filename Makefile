# Thin wrapper: `make test` and `make report` work from a fresh clone on Debian 12 (as root they
# install missing packages; otherwise they print the apt-get command and stop).
BUILD ?= build
TIER ?= quick
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test report bench clean

all: build

deps:
	@./scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1500

report: build
	@./scripts/report.sh $(BUILD) $(TIER) $(JOBS)

bench: build
	@mkdir -p reports/bench
	@$(BUILD)/bench --benchmark_out=reports/bench/bench.json --benchmark_out_format=json --benchmark_counters_tabular=true

clean:
	rm -rf $(BUILD)
