# TeleFMG: thin wrappers. `make help` lists the targets.
SHELL := /bin/bash
PY ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
BUILD := build
CXX ?= g++
CORE_SRC := $(wildcard firmware/core/*.cpp)
WARN_FLAGS := $(shell cat firmware/warning_flags.txt)  # one list for every build, platformio.ini too
CXXFLAGS_COMMON := -std=c++17 $(WARN_FLAGS) -fno-exceptions -fno-rtti
SAN := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all

PHONY_EXTRA := version view-assets ros demo-banner fuzz-host lint format teensy teensy-core-check system-deps-test system-deps-demo
.PHONY: $(PHONY_EXTRA) help setup test test-slow test-libemg test-firmware test-python native firmware-check bench fuzz demo model qemu-test flash clean vectors table3 calibrate-sim new-users ladder

help:  ## list targets
	@grep -hE '^[a-z0-9-]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/'

PACKAGES := host hil_sim model_export teleop view
# pip quiet: a machine's pip.conf may name index folders that are absent; their warnings say nothing here
PIP_QUIET := 2> >(grep -v '^WARNING: Location .* is ignored' >&2)
$(VENV)/.done: $(addsuffix /pyproject.toml,$(PACKAGES))
	@echo "setting up $(VENV): PyPI packages, PyTorch CPU 2.13.0 and the five packages (about 2 minutes)"
	@$(PY) -m venv $(VENV)
	@$(VPY) -m pip install -q --upgrade pip $(PIP_QUIET)
	@$(VPY) -m pip install -q torch==2.13.0 $(PIP_QUIET)
	@$(VPY) -m pip install -q -e 'host[dev,record,lsl]' -e hil_sim -e model_export -e 'teleop[table3,lsl,ros2]' -e 'view[test,calibrate]' $(PIP_QUIET)
	@touch $@

setup: $(VENV)/.done view-assets  ## create .venv with the driver, emulator, models and test tools

# The page's 3-D hand: three.js from the npm registry (pinned in view/package-lock.json), copied
# into the package's static files so the view and its wheel serve it themselves (never a CDN).
VIEW_VENDOR := view/src/telefmg_view/static/vendor/three
$(VIEW_VENDOR)/.done: view/package.json view/package-lock.json Makefile
	@command -v npm >/dev/null || { echo "npm missing: apt-get install npm (tools/system-deps.sh installs it)"; exit 1; }
	@echo "view assets: three.js from npm (view/package-lock.json)"
	@npm ci --prefix view --no-audit --no-fund --no-update-notifier --loglevel=error >/dev/null
	@rm -rf $(VIEW_VENDOR) && mkdir -p $(VIEW_VENDOR)/build $(VIEW_VENDOR)/addons/loaders $(VIEW_VENDOR)/addons/controls $(VIEW_VENDOR)/addons/utils
	@cd view/node_modules/three && cp build/three.module.js build/three.core.js ../../../$(VIEW_VENDOR)/build/ \
	  && cp examples/jsm/loaders/STLLoader.js ../../../$(VIEW_VENDOR)/addons/loaders/ \
	  && cp examples/jsm/controls/OrbitControls.js ../../../$(VIEW_VENDOR)/addons/controls/ \
	  && cp examples/jsm/utils/BufferGeometryUtils.js ../../../$(VIEW_VENDOR)/addons/utils/ \
	  && cp LICENSE package.json ../../../$(VIEW_VENDOR)/
	@touch $@

view-assets: $(VIEW_VENDOR)/.done  ## the live view's JavaScript libraries (three.js) from npm into its static files

vectors: setup  ## regenerate protocol/vectors from protocol/make_vectors.py
	$(VPY) protocol/make_vectors.py

$(BUILD)/gen/vectors_generated.inc: protocol/vectors/golden.json protocol/vectors/negative.json tools/vectors_to_cpp.py
	$(PY) tools/vectors_to_cpp.py protocol/vectors $@

$(BUILD)/firmware_tests: $(CORE_SRC) $(wildcard firmware/core/*.hpp) $(wildcard firmware/tests/*.cpp firmware/tests/*.hpp) $(BUILD)/gen/vectors_generated.inc
	$(CXX) $(CXXFLAGS_COMMON) -Wno-conversion -fexceptions $(SAN) -g -I$(BUILD)/gen $(CORE_SRC) firmware/tests/*.cpp -o $@

test-firmware: $(BUILD)/firmware_tests  ## C++ core tests under ASan/UBSan
	$(BUILD)/firmware_tests

# Four workers on two cores: many tests wait on the emulator's real time (433 s against 483 s with
# three, one run each on this 2-core machine). The suites that measure rates or follow real-time
# timelines share one worker, one after another (tests/conftest.py); one intra-op thread per worker
# so the workers do not fight over the cores.
TEST_WORKERS ?= 3
PYTEST := OMP_NUM_THREADS=1 $(VENV)/bin/pytest -q tests --ignore=tests/qemu --ignore=tests/with_libemg -n $(TEST_WORKERS) --dist loadgroup
test-python: setup native  ## pytest without the slow tier: codec, emulator, driver, models, teleop, packaging
	$(PYTEST) -m "not slow" --durations=10

# The slow tier: tests measured over 8 s (tests/slow.txt, tools/slow_tests.py) and those marked slow:
# real-time end to end runs, the browser, the wheels, training. CI runs it after make test.
test-slow: setup native qemu-images  ## pytest's slow tier: the end-to-end runs, browser, wheels, training, LibEMG
	$(PYTEST) -m slow --durations=15
	@$(MAKE) --no-print-directory test-libemg

# LibEMG pins numpy<2 and brings its own stack (opencv, numba, pygame ...): it gets a venv of its own
# with the driver and the emulator beside it (about 3 minutes to build on a fresh machine).
LIBEMG_VENV := .venv-libemg
$(LIBEMG_VENV)/.done: host/pyproject.toml hil_sim/pyproject.toml
	@echo "setting up $(LIBEMG_VENV): LibEMG from PyPI, the driver and the emulator (about 3 minutes)"
	@$(PY) -m venv $(LIBEMG_VENV)
	@$(LIBEMG_VENV)/bin/python -m pip install -q --upgrade pip $(PIP_QUIET)
	@$(LIBEMG_VENV)/bin/python -m pip install -q -e 'host[record,libemg]' -e hil_sim pytest pytest-timeout $(PIP_QUIET)
	@touch $@

test-libemg: $(LIBEMG_VENV)/.done native  ## LibEMG from PyPI reads the band (streamer) and a recording (offline)
	OMP_NUM_THREADS=1 $(LIBEMG_VENV)/bin/pytest -q tests/with_libemg --durations=5

PY_PKGS := host:telefmg hil_sim:hil_sim model_export:model_export teleop:teleop view:telefmg_view
PY_SRC := host/src/telefmg hil_sim/src/hil_sim model_export/src/model_export teleop/src/teleop view/src/telefmg_view
CPP_SRC := $(wildcard firmware/core/*.[ch]pp firmware/ports/*/*.[ch]pp firmware/tests/*.[ch]pp firmware/fuzz/*.cpp bench/*.cpp)
lint: setup  ## ruff (lint + format check), mypy (--strict on host and hil_sim), clang-format on the firmware
	$(VENV)/bin/ruff check $(PY_SRC) tests bench tools protocol research
	$(VENV)/bin/ruff format --check $(PY_SRC) tests bench tools protocol research
	@for p in $(PY_PKGS); do d=$${p%%:*}; echo "mypy $$d"; $(VENV)/bin/mypy --config-file $$d/pyproject.toml $$d/src/$${p##*:} || exit 1; done
	@echo "mypy research"; $(VENV)/bin/mypy --config-file model_export/pyproject.toml research  # plain: the studies
	@command -v clang-format >/dev/null || { echo "clang-format missing: apt-get install clang-format"; exit 1; }
	clang-format --dry-run --Werror $(CPP_SRC)

format: setup  ## apply ruff format and clang-format
	$(VENV)/bin/ruff check --fix $(PY_SRC) tests bench tools protocol research
	$(VENV)/bin/ruff format $(PY_SRC) tests bench tools protocol research
	clang-format -i $(CPP_SRC)

system-deps-test:  ## the Debian packages make test needs (tools/system-deps.sh), installed when run as root
	PY=$(PY) tools/system-deps.sh test

ros: setup  ## ROS 1 from Debian (rospy, rosmaster, sensor_msgs) and cyclonedds for the ros1:// and ros2:// sinks
	PY=$(PY) tools/system-deps.sh ros

system-deps-demo:  ## the Debian packages make demo needs, installed when run as root
	PY=$(PY) tools/system-deps.sh demo

test: system-deps-test  ## everything CI runs: lint and the builds side by side, then QEMU, then pytest
	@$(MAKE) --no-print-directory -j2 -Otarget lint test-firmware firmware-check teensy teensy-model native
	@$(MAKE) --no-print-directory qemu-test
	@$(MAKE) --no-print-directory test-python

clean:
	rm -rf $(BUILD)

version:  ## set the release number: make version V=X.Y.Z (VERSION, then every pyproject)
	$(PY) tools/set_version.py $(V)

ARM_CXX := arm-none-eabi-g++
ARM_FLAGS := -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -Os -fno-exceptions -fno-rtti \
  -ffunction-sections -fdata-sections -std=c++17 $(WARN_FLAGS)
ARM_OBJ := $(patsubst firmware/core/%.cpp,$(BUILD)/arm/core/%.o,$(CORE_SRC))

$(BUILD)/arm/core/%.o: firmware/core/%.cpp $(wildcard firmware/core/*.hpp)
	@mkdir -p $(dir $@)
	$(ARM_CXX) $(ARM_FLAGS) -c $< -o $@

$(BUILD)/arm/check.elf: $(ARM_OBJ) firmware/ports/arm_check/main.cpp
	$(ARM_CXX) $(ARM_FLAGS) --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections firmware/ports/arm_check/main.cpp $(ARM_OBJ) -o $@

firmware-check: $(BUILD)/arm/check.elf  ## cross-build core/ for the Teensy's Cortex-M7, print sizes
	@echo "core/ objects (Cortex-M7, -Os):"
	@arm-none-eabi-size -t $(ARM_OBJ)
	@echo "test image (core + null HAL, newlib-nano):"
	@arm-none-eabi-size $(BUILD)/arm/check.elf
	@text=$$(arm-none-eabi-size -t $(ARM_OBJ) | tail -1 | awk '{print $$1}'); \
	  if [ $$text -ge 20480 ]; then echo "core text $$text B exceeds 20 KB"; exit 1; fi; \
	  echo "core text: $$text B (limit 20480: it runs from the Teensy's ITCM, beside the model arena in RAM1)"

NATIVE_LIB := hil_sim/src/hil_sim/_native/libtelefmg_sim.so
NATIVE_SRC := $(wildcard firmware/ports/native/*.cpp)
$(NATIVE_LIB): $(CORE_SRC) $(NATIVE_SRC) $(wildcard firmware/core/*.hpp firmware/ports/native/*.hpp)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS_COMMON) -O2 -fPIC -shared $(CORE_SRC) $(NATIVE_SRC) -o $@

native: $(NATIVE_LIB)  ## build the firmware core for the emulator (shared library for hil_sim)

demo: demo-banner system-deps-demo setup native  ## emulator band -> baseline -> shipped streaming TCN -> Allegro hand in MuJoCo; GIF, strip, summary (ON_DEVICE=1: the band runs the TCN)
	MUJOCO_GL=$${MUJOCO_GL:-osmesa} $(VENV)/bin/telefmg demo --out telefmg-demo $(if $(ON_DEVICE),--on-device)

demo-banner:
	@echo "make demo: the emulated band drives the Allegro hand through 5 gestures and 5 grasps; about 2 minutes, plus about 3 to install on a fresh machine"

MODEL_DATA := $(BUILD)/model-data
model: setup native  ## regenerate the shipped demo models (ONNX in host/src/telefmg/assets, the plain TCN's checkpoint in model_export) from emulator data
	rm -rf $(MODEL_DATA)
	$(VPY) -m model_export.demo_recipe $(MODEL_DATA)
	cd $(MODEL_DATA) && $(abspath $(VPY)) -m model_export.demo_model \
	  --onnx-out $(abspath host/src/telefmg/assets) --model-out $(abspath model_export/src/model_export/assets/tcn_demo.pt)
	cd $(MODEL_DATA) && $(abspath $(VPY)) -m model_export.demo_model --adapt film --name tcn_film --label-lead-ms 0 \
	  --onnx-out $(abspath host/src/telefmg/assets) --model-out $(abspath $(MODEL_DATA))/tcn_film.pt

calibrate-sim: setup native  ## fit the emulator's one severity to the paper's FC-NN error (13.3 deg); writes hil_sim/src/hil_sim/calibration.json
	$(VPY) -m research.sim_calibration --out hil_sim/src/hil_sim/calibration.json

new-users: setup native  ## zero-shot multi-user model, glove-free calibration, paper's fine-tuning -> bench/results.json, docs
	$(VPY) -m research.new_users --out build/new-users --results bench/results.json

LADDER := build/ladder
ladder: setup native  ## the generalisation ladder (paper protocol, emulator) and on the shipped FlexGrid data -> build/ladder, bench/results.json (about 50 min)
	$(VENV)/bin/telefmg sim-dataset --out $(LADDER)/data --user train --sessions 20 --minutes 10.6375 --seed 0 --jobs 2 --force
	for u in 100 101 102 103 104; do $(VENV)/bin/telefmg sim-dataset --out $(LADDER)/data/new --user pop$$u \
	  --sessions 1 --minutes 5 --seed 500 --jobs 2 --force || exit 1; done
	$(VENV)/bin/telefmg ladder --data $(LADDER)/data/train.h5 --new-users $(LADDER)/data/new/pop10[0-4].h5 \
	  --val-donnings 1 --test-donnings 5 --archs mean,ridge,rf,fcnn,tcn,ridge+donning,rf+donning,fcnn+donning,tcn+donning,fcnn+film,tcn+film,fcnn+coral,tcn+coral \
	  --augment physics --epochs 10 --max-steps 300 --no-progress --out $(LADDER)/emulator --results bench/results.json
	$(VENV)/bin/telefmg external-check --data datasets/flexgrid --epochs 15 --no-progress --out $(LADDER)/flexgrid \
	  --results bench/results.json

TABLE3_SEEDS ?= 7,17,27,37,47
table3: setup native  ## the paper's Table III in simulation: 20 attempts per task, 5 users, before/after fine-tuning (paper's and guarded), with and without the pose snapper, mean over TABLE3_SEEDS -> docs/TABLE3.md, figures -> bench/results.json (ON_DEVICE=1: one seed, each model on the band too -> docs/TABLE3_ON_DEVICE.md)
	MUJOCO_GL=$${MUJOCO_GL:-osmesa} $(VENV)/bin/telefmg table3 --out docs --results bench/results.json \
	  $(if $(ON_DEVICE),--on-device,--seeds $(TABLE3_SEEDS) --jobs 2 --snap)

include firmware/teensy41.mk

flash:  ## upload to a Teensy 4.1 from your own PC: PlatformIO when installed, else teensy_loader_cli with the .hex of make teensy (ENV=glove for the glove)
	@env=$${ENV:-band}; case $$env in band) pio_env=teensy41;; glove) pio_env=teensy41_glove;; \
	  *) echo "ENV must be band or glove"; exit 2;; esac; \
	if command -v pio >/dev/null; then cd firmware && pio run -e $$pio_env -t upload; \
	elif command -v teensy_loader_cli >/dev/null; then $(MAKE) --no-print-directory teensy && \
	  echo "press the Teensy's button if it does not start loading" && \
	  teensy_loader_cli --mcu=TEENSY41 -w -v $(T41)/$$env.hex; \
	else echo "neither pio nor teensy_loader_cli found: pip install platformio, or apt-get install teensy-loader-cli"; exit 1; fi

$(BUILD)/bench_frame_cost: bench/frame_cost.cpp $(CORE_SRC) $(wildcard firmware/core/*.hpp)
	@mkdir -p $(BUILD)
	$(CXX) $(CXXFLAGS_COMMON) -O2 -g bench/frame_cost.cpp $(CORE_SRC) -o $@

$(BUILD)/bench_model_cost: bench/model_cost.cpp $(CORE_SRC) $(wildcard firmware/core/*.hpp)
	@mkdir -p $(BUILD)
	$(CXX) $(CXXFLAGS_COMMON) -O2 -g bench/model_cost.cpp $(CORE_SRC) -o $@

bench: setup native qemu-images $(BUILD)/bench_frame_cost $(BUILD)/bench_model_cost  ## print every benchmark figure, write bench/results.json
	PYTHONPATH=. $(VPY) bench/run.py

QEMU_SRC := firmware/ports/qemu_m7/startup.cpp firmware/ports/qemu_m7/qemu_hal.cpp
QEMU_LD := -T firmware/ports/qemu_m7/mps2_an500.ld -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections

$(BUILD)/qemu/band.elf: $(ARM_OBJ) $(QEMU_SRC) firmware/ports/qemu_m7/main.cpp $(wildcard firmware/ports/qemu_m7/*.hpp) firmware/ports/qemu_m7/mps2_an500.ld
	@mkdir -p $(dir $@)
	$(ARM_CXX) $(ARM_FLAGS) $(QEMU_LD) $(QEMU_SRC) firmware/ports/qemu_m7/main.cpp $(ARM_OBJ) -o $@

$(BUILD)/qemu/vectors.elf: $(ARM_OBJ) firmware/ports/qemu_m7/startup.cpp firmware/ports/qemu_m7/vector_main.cpp firmware/tests/vector_outcome.hpp $(BUILD)/gen/vectors_generated.inc
	@mkdir -p $(dir $@)
	$(ARM_CXX) $(ARM_FLAGS) -Wno-conversion -I$(BUILD)/gen $(QEMU_LD) firmware/ports/qemu_m7/startup.cpp firmware/ports/qemu_m7/vector_main.cpp $(ARM_OBJ) -o $@

$(BUILD)/qemu/model.elf: $(ARM_OBJ) firmware/ports/qemu_m7/startup.cpp firmware/ports/qemu_m7/model_main.cpp $(wildcard firmware/ports/qemu_m7/*.hpp)
	@mkdir -p $(dir $@)
	$(ARM_CXX) $(ARM_FLAGS) $(QEMU_LD) firmware/ports/qemu_m7/startup.cpp firmware/ports/qemu_m7/model_main.cpp $(ARM_OBJ) -o $@

QEMU_PKG_IMAGE := hil_sim/src/hil_sim/_native/band_m7.elf
$(QEMU_PKG_IMAGE): $(BUILD)/qemu/band.elf
	@mkdir -p $(dir $@)
	cp $< $@

qemu-images: $(BUILD)/qemu/band.elf $(BUILD)/qemu/vectors.elf $(BUILD)/qemu/model.elf $(QEMU_PKG_IMAGE)

qemu-test: setup qemu-images  ## the core as Cortex-M7 code under qemu-system-arm: vectors, 500+ frames, sizes, stack
	@echo "Cortex-M7 band image (text = flash, data + bss = RAM):"
	@arm-none-eabi-size $(BUILD)/qemu/band.elf $(BUILD)/qemu/vectors.elf
	timeout 120 qemu-system-arm -M mps2-an500 -nographic -monitor none -serial stdio -semihosting-config enable=on,target=native -kernel $(BUILD)/qemu/vectors.elf
	TELEFMG_QEMU_IMAGE=$(BUILD)/qemu/band.elf timeout 170 $(VENV)/bin/pytest -q -s tests/qemu

FUZZ_S ?= 60
$(BUILD)/fuzz_parser: firmware/fuzz/fuzz_parser.cpp $(CORE_SRC) $(wildcard firmware/core/*.hpp)
	@mkdir -p $(BUILD)/fuzz_corpus
	@command -v clang++ >/dev/null || { echo "make fuzz needs clang (libFuzzer): apt-get install clang"; exit 1; }
	clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all firmware/fuzz/fuzz_parser.cpp $(CORE_SRC) -o $@

fuzz-host: setup  ## the host's recording reader (mutated HDF5 files) and CLI argument parsing for FUZZ_S seconds each
	$(VPY) tools/fuzz_host.py --seconds $(FUZZ_S)

fuzz: fuzz-host $(BUILD)/fuzz_parser  ## libFuzzer on the command parser, frame decoder and device, then fuzz-host (not in CI)
	python3 -c "import json,pathlib; [pathlib.Path('$(BUILD)/fuzz_corpus/'+v['name']).write_bytes(bytes.fromhex(v['hex'])) for f in ('golden','negative') for v in json.load(open('protocol/vectors/'+f+'.json'))]"
	$(BUILD)/fuzz_parser -max_total_time=$(FUZZ_S) -print_final_stats=1 $(BUILD)/fuzz_corpus
