# The real Teensy 4.1 images (band and glove) with Debian's arm-none-eabi-gcc and the Teensy core,
# no PlatformIO. Included by the top-level Makefile; `make teensy`.
# The core is vendored (firmware/third_party/teensy4, pinned); TEENSY_CORE=DIR builds against another copy.
TEENSY_CORE_DEFAULT := $(firstword $(wildcard firmware/third_party/teensy4/imxrt1062_t41.ld \
  $(HOME)/.platformio/packages/framework-arduinoteensy/cores/teensy4/imxrt1062_t41.ld))
TEENSY_CORE ?= $(patsubst %/,%,$(dir $(TEENSY_CORE_DEFAULT)))
T41 := $(BUILD)/teensy41
# The core's own flags for a Teensy 4.1, as its upstream Makefile has them.
T41_CPU := -mcpu=cortex-m7 -mfloat-abi=hard -mfpu=fpv5-d16 -mthumb
T41_DEFS := -DF_CPU=600000000 -DUSB_SERIAL -DLAYOUT_US_ENGLISH -D__IMXRT1062__ -DARDUINO=10813 -DTEENSYDUINO=159 \
  -DARDUINO_TEENSY41
T41_BASE := -g -O2 $(T41_CPU) $(T41_DEFS) -ffunction-sections -fdata-sections
T41_CPPFLAGS := $(T41_BASE) -I$(TEENSY_CORE)
T41_OWN_CPPFLAGS := $(T41_BASE) -isystem $(TEENSY_CORE)  # the core's headers are not held to our warnings
T41_CXXFLAGS := -felide-constructors -fno-exceptions -fpermissive -fno-rtti -Wno-error=narrowing
# The project's own flags: one list, shared with platformio.ini (warnings are errors in our files only).
T41_OWN_FLAGS := -std=gnu++17 $(WARN_FLAGS)
T41_LDFLAGS := -Os -Wl,--gc-sections,--relax $(T41_CPU) -T$(TEENSY_CORE)/imxrt1062_t41.ld
# Budgets (ours, below the chip's 7936 KB flash and 512 KB RAM1 = ITCM + DTCM in 32 KB banks): the
# firmware is ~50 KB; a budget this tight catches an accidental library or table pulled in. RAM1 holds
# the model's 320 KB arena besides (main.cpp), and leaves 128 KB of DTCM to the stack.
T41_FLASH_BUDGET := 131072
T41_RAM1_BUDGET := 393216

T41_CORE_SRC := $(wildcard $(TEENSY_CORE)/*.c $(TEENSY_CORE)/*.cpp $(TEENSY_CORE)/*.S)
T41_CORE_OBJ := $(patsubst $(TEENSY_CORE)/%,$(T41)/core/%.o,$(T41_CORE_SRC))
T41_OWN_SRC := $(CORE_SRC) $(wildcard firmware/ports/teensy41/*.cpp)
T41_HDR := $(wildcard firmware/core/*.hpp firmware/ports/teensy41/*.hpp)

$(T41)/core/%.c.o: $(TEENSY_CORE)/%.c
	@mkdir -p $(dir $@)
	@arm-none-eabi-gcc $(T41_CPPFLAGS) -c $< -o $@
$(T41)/core/%.cpp.o: $(TEENSY_CORE)/%.cpp
	@mkdir -p $(dir $@)
	@arm-none-eabi-g++ $(T41_CPPFLAGS) -std=gnu++17 $(T41_CXXFLAGS) -c $< -o $@
$(T41)/core/%.S.o: $(TEENSY_CORE)/%.S
	@mkdir -p $(dir $@)
	@arm-none-eabi-gcc $(T41_CPPFLAGS) -x assembler-with-cpp -c $< -o $@

# The core as an archive, linked as Teensyduino links it: only the members the images need are pulled in.
$(T41)/core.a: $(T41_CORE_OBJ)
	@rm -f $@
	@arm-none-eabi-ar rcs $@ $^

# make teensy MODEL=FILE.fmgm: the band image carries that blob in flash and runs it from boot. The
# choice is kept in a file, so switching MODEL (or dropping it) relinks the band.
T41_MODEL_FILE := $(if $(MODEL),$(abspath $(MODEL)))
T41_MODEL_CHOICE := $(T41)/model.choice
$(shell mkdir -p $(T41) && { [ -f $(T41_MODEL_CHOICE) ] && [ "$$(cat $(T41_MODEL_CHOICE))" = "$(T41_MODEL_FILE)" ] || \
  echo "$(T41_MODEL_FILE)" > $(T41_MODEL_CHOICE); })

# $(1): image, $(2): its object folder, $(3): its defines, $(4): more of its inputs
define T41_IMAGE
$(T41)/$(2)/%.o: firmware/%.cpp $(T41_HDR) firmware/warning_flags.txt
	@mkdir -p $$(dir $$@)
	arm-none-eabi-g++ $(T41_OWN_CPPFLAGS) $(T41_CXXFLAGS) $(T41_OWN_FLAGS) $(3) -c $$< -o $$@
$(T41)/$(1).elf: $(patsubst firmware/%.cpp,$(T41)/$(2)/%.o,$(T41_OWN_SRC)) $(T41)/core.a $(4)
	arm-none-eabi-gcc $(T41_LDFLAGS) -o $$@ $$(filter %.o %.a,$$^) -lm -lstdc++
$(T41)/$(1).hex: $(T41)/$(1).elf
	arm-none-eabi-objcopy -O ihex -R .eeprom $$< $$@
endef
ifeq ($(T41_MODEL_FILE),)
$(eval $(call T41_IMAGE,band,band,-DTELEFMG_BAND,$(T41_MODEL_CHOICE)))
else
$(eval $(call T41_IMAGE,band,band-model,-DTELEFMG_BAND -DTELEFMG_BUILTIN_MODEL,$(T41)/band-model/builtin_model.o $(T41_MODEL_CHOICE)))
$(T41)/band-model/builtin_model.o: firmware/ports/teensy41/builtin_model.S $(wildcard $(T41_MODEL_FILE)) | teensy-model-check
	@mkdir -p $(dir $@)
	arm-none-eabi-gcc $(T41_CPU) -x assembler-with-cpp -DTELEFMG_MODEL_FILE='"$(T41_MODEL_FILE)"' -c $< -o $@
endif
$(eval $(call T41_IMAGE,glove,glove,-DTELEFMG_GLOVE,))

# the blob checked as the band will check it (CRC, shapes), before it goes into an image
MODEL_CHECK ?= yes
teensy-model-check:
	@[ -f "$(T41_MODEL_FILE)" ] || { echo "MODEL=$(MODEL): no such file (make one with telefmg export --on-device)"; exit 1; }
	@if [ "$(MODEL_CHECK)" = no ]; then :; elif [ -x $(VPY) ]; then PYTHONPATH=host/src $(VPY) -m telefmg.protocol.model_blob "$(T41_MODEL_FILE)"; \
	  else echo "MODEL=$(MODEL): not checked (no .venv: make setup); the band refuses a bad blob at boot"; fi

teensy-core-check:
	@if [ -z "$(TEENSY_CORE)" ] || [ ! -f "$(TEENSY_CORE)/imxrt1062_t41.ld" ]; then \
	  echo "no Teensy 4.x core at '$(TEENSY_CORE)': set TEENSY_CORE=DIR (the vendored firmware/third_party/teensy4,"; \
	  echo "the teensy4/ folder of PaulStoffregen/cores, or PlatformIO's framework-arduinoteensy/cores/teensy4)"; exit 1; fi

teensy: teensy-core-check $(T41)/band.hex $(T41)/glove.hex  ## the real Teensy 4.1 images (band, glove) from core/ + ports/teensy41 + the Teensy core
	@for img in band glove; do \
	  set -- $$(arm-none-eabi-size -A $(T41)/$$img.elf | awk '\
	    /^\.text|^\.fini|^\.ARM\.exidx|^\.data / {flash += $$2} \
	    /^\.text\.itcm|^\.fini|^\.ARM\.exidx/ {itcm += $$2} /^\.data |^\.bss / {dtcm += $$2} \
	    /^\.bss\.dma/ {ram2 += $$2} END {print flash, itcm, dtcm, ram2}'); \
	  ram1=$$(( $$2 + $$3 )); model=0; \
	  [ $$img = band ] && [ -n "$(T41_MODEL_FILE)" ] && model=$$(stat -c %s "$(T41_MODEL_FILE)"); \
	  echo "$$img: flash $$1 B = firmware $$(( $$1 - model )) (budget $(T41_FLASH_BUDGET)) + model $$model, RAM1 $$ram1 B = ITCM $$2 + DTCM $$3 (budget $(T41_RAM1_BUDGET)), RAM2 $$4 B"; \
	  [ $$(( $$1 - model )) -le $(T41_FLASH_BUDGET) ] && [ $$ram1 -le $(T41_RAM1_BUDGET) ] || { echo "$$img over budget"; exit 1; }; \
	done

# make test's check of the compiled-in way: the band image with the shipped int8 model in flash, in
# its own folder (tests/firmware/test_teensy_image.py reads it); the blob's checks are pytest's there
TEENSY_MODEL := host/src/telefmg/assets/tcn_demo.fmgm
teensy-model: teensy-core-check  ## the band image with the shipped model compiled in (build/teensy41-model), as make teensy MODEL= builds it
	@$(MAKE) --no-print-directory teensy MODEL=$(TEENSY_MODEL) T41=$(BUILD)/teensy41-model MODEL_CHECK=no
