# The README's entry points. Each installs what is missing first (scripts/setup.sh).
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
FUZZ_SECONDS ?= 15

.PHONY: setup build demo test unit-test fuzz sanitize bench clean

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: setup $(BUILD)/CMakeCache.txt
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	@bash scripts/demo.sh $(BUILD)

# The whole test suite through ctest, then each libFuzzer target for FUZZ_SECONDS.
test: unit-test fuzz

unit-test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

fuzz: setup
	@bash scripts/fuzz.sh $(FUZZ_SECONDS)

# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang-14).
sanitize: setup
	@bash scripts/sanitize.sh

bench: build
	@bash bench/run.sh $(BUILD)

clean:
	rm -rf $(BUILD) build-san
