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
# Budgets (ours, far below the chip's 7936 KB flash and 512 KB RAM1 = ITCM + DTCM in 32 KB banks):
# the firmware is ~30 KB; a budget this tight catches an accidental library or table pulled in.
T41_FLASH_BUDGET := 131072
T41_RAM1_BUDGET := 131072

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

# $(1): band or glove, $(2): its define
define T41_IMAGE
$(T41)/$(1)/%.o: firmware/%.cpp $(T41_HDR) firmware/warning_flags.txt
	@mkdir -p $$(dir $$@)
	arm-none-eabi-g++ $(T41_OWN_CPPFLAGS) $(T41_CXXFLAGS) $(T41_OWN_FLAGS) $(2) -c $$< -o $$@
$(T41)/$(1).elf: $(patsubst firmware/%.cpp,$(T41)/$(1)/%.o,$(T41_OWN_SRC)) $(T41)/core.a
	arm-none-eabi-gcc $(T41_LDFLAGS) -o $$@ $$^ -lm -lstdc++
$(T41)/$(1).hex: $(T41)/$(1).elf
	arm-none-eabi-objcopy -O ihex -R .eeprom $$< $$@
endef
$(eval $(call T41_IMAGE,band,-DTELEFMG_BAND))
$(eval $(call T41_IMAGE,glove,-DTELEFMG_GLOVE))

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
	  ram1=$$(( $$2 + $$3 )); \
	  echo "$$img: flash $$1 B (budget $(T41_FLASH_BUDGET)), RAM1 $$ram1 B = ITCM $$2 + DTCM $$3 (budget $(T41_RAM1_BUDGET)), RAM2 $$4 B"; \
	  [ $$1 -le $(T41_FLASH_BUDGET) ] && [ $$ram1 -le $(T41_RAM1_BUDGET) ] || { echo "$$img over budget"; exit 1; }; \
	done
