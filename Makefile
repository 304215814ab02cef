# Thin wrapper over CMake: `make run` (set up, build, run the main job), `make test`, `make bench`.
BUILD_DIR ?= build
JOBS ?= 2
CMAKE_FLAGS ?=

.PHONY: deps configure build run test bench clean

deps:
	bash deploy/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

run: build
	$(BUILD_DIR)/tools/rfgrasp-robot/rfgrasp-robot --config configs/cells/sim-default.yaml

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS)

bench: build
	$(BUILD_DIR)/core/robot/robot_bench

clean:
	rm -rf $(BUILD_DIR)
