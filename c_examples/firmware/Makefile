# alsm firmware examples: bare-metal C99 programs that link libalsm.a, for QEMU's
# mps2-an386 (Cortex-M4F, hard float) and microbit (Cortex-M0, no FPU).
#
#   make            build the three images into build/
#   make run        run them in QEMU (semihosting output, exit status 0 on success)
#   make TRACE=path/to/trace.h   use another STO trace (e.g. from `alsm-sim trace`)
#   make realtime   the same trace stepped by a 1 kHz SysTick interrupt (realtime.c), three images
#   make run-realtime   run those (bench/realtime.sh prints their table)
#
# Copying this into your project: you need the header (include/alsm.h), libalsm.a built
# for your core (cargo build --manifest-path capi/Cargo.toml --release --target <rust target>), the compiler
# flags of your core below, and --gc-sections. startup.c and the .ld files are an example
# only; your vendor's startup code and linker script do the same job.

ROOT        := ../..
BUILD       := build
CC          := arm-none-eabi-gcc
QEMU        := qemu-system-arm
CARGO       ?= cargo
CARGO_TARGET_DIR ?= $(abspath $(ROOT)/target)
TRACE       ?= $(BUILD)/trace.h
TRACE_SEED  ?= 7
# cargo flags of the library's features, e.g. "--no-default-features --features fixed"
# (docs/c-api.md); empty: the default build, which has them all.
CAPI_FEATURES ?=
# The cargo profile of libalsm.a: release (speed) or small (flash; capi/Cargo.toml).
CAPI_PROFILE ?= release

# Per core: the Rust target of libalsm.a, and the matching gcc flags.
M4F_RUST    := thumbv7em-none-eabihf
M4F_FLAGS   := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
M0_RUST     := thumbv6m-none-eabi
M0_FLAGS    := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft

CFLAGS      := -std=c99 -O2 -g -Wall -Wextra -Wpedantic -Werror -ffreestanding \
               -ffunction-sections -fdata-sections -I$(ROOT)/include -I$(dir $(TRACE)) -I.
LDFLAGS     := -nostdlib -Wl,--gc-sections -Wl,-z,noexecstack -L.
LIBS        := -lgcc

LIB_M4F     := $(CARGO_TARGET_DIR)/$(M4F_RUST)/$(CAPI_PROFILE)/libalsm.a
LIB_M0      := $(CARGO_TARGET_DIR)/$(M0_RUST)/$(CAPI_PROFILE)/libalsm.a
SOURCES     := firmware.c startup.c board.h report.h

IMAGES      := $(BUILD)/mps2-an386-f32.elf $(BUILD)/mps2-an386-fixed.elf $(BUILD)/microbit-fixed.elf

all: $(IMAGES)

$(BUILD):
	mkdir -p $(BUILD)

# The synthetic trace (seeded), until the simulator exports the arm-world's.
$(BUILD)/trace.h: synthetic_trace.rs $(ROOT)/examples/firmware_trace.rs | $(BUILD)
	$(CARGO) run --quiet --manifest-path $(ROOT)/Cargo.toml --example firmware_trace -- $(TRACE_SEED) > $@

# libalsm.a for each core (cargo decides whether it is up to date).
$(LIB_M4F) $(LIB_M0): FORCE
	$(CARGO) build --quiet --manifest-path $(ROOT)/capi/Cargo.toml --profile $(CAPI_PROFILE) \
	  --target $(if $(findstring $(M0_RUST),$@),$(M0_RUST),$(M4F_RUST)) --target-dir $(CARGO_TARGET_DIR) \
	  $(CAPI_FEATURES)

# Cortex-M4F, f32 step. SysTick runs at 25 MHz: 40 instructions per tick under -icount 0.
$(BUILD)/mps2-an386-f32.elf: $(SOURCES) $(TRACE) $(LIB_M4F) mps2-an386.ld sections.ld | $(BUILD)
	$(CC) $(M4F_FLAGS) $(CFLAGS) -DFW_ARITHMETIC=ALSM_ARITHMETIC_F32 -DINSTRUCTIONS_PER_TICK_X2=80 \
	  firmware.c startup.c $(LIB_M4F) $(LIBS) $(LDFLAGS) -Tmps2-an386.ld -Wl,-Map=$@.map -o $@

# Cortex-M4F, fixed-point step.
$(BUILD)/mps2-an386-fixed.elf: $(SOURCES) $(TRACE) $(LIB_M4F) mps2-an386.ld sections.ld | $(BUILD)
	$(CC) $(M4F_FLAGS) $(CFLAGS) -DFW_ARITHMETIC=ALSM_ARITHMETIC_FIXED -DINSTRUCTIONS_PER_TICK_X2=80 \
	  firmware.c startup.c $(LIB_M4F) $(LIBS) $(LDFLAGS) -Tmps2-an386.ld -Wl,-Map=$@.map -o $@

# Cortex-M0, fixed-point step. SysTick runs at 16 MHz: 62.5 instructions per tick.
$(BUILD)/microbit-fixed.elf: $(SOURCES) $(TRACE) $(LIB_M0) microbit.ld sections.ld | $(BUILD)
	$(CC) $(M0_FLAGS) $(CFLAGS) -DFW_ARITHMETIC=ALSM_ARITHMETIC_FIXED -DINSTRUCTIONS_PER_TICK_X2=125 \
	  firmware.c startup.c $(LIB_M0) $(LIBS) $(LDFLAGS) -Tmicrobit.ld -Wl,-Map=$@.map -o $@

# Real time (realtime.c): one alsm_step per 1 ms SysTick tick at a stated core clock. QEMU's
# SysTick counts at the board's clock (SYSTICK_HZ) and -icount shift=0 runs one instruction per
# ns, so a tick of CORE_HZ / 1000 cycles is CORE_HZ / 1000 instructions (one per cycle).
M4F_CORE_HZ := 64000000
M0_CORE_HZ  := 48000000
MPS2_SYSTICK_HZ     := 25000000
MICROBIT_SYSTICK_HZ := 16000000
RT_SOURCES  := realtime.c startup.c board.h report.h
RT_IMAGES   := $(BUILD)/realtime-mps2-an386-f32.elf $(BUILD)/realtime-mps2-an386-fixed.elf \
               $(BUILD)/realtime-microbit-fixed.elf
realtime: $(RT_IMAGES)

# The two Cortex-M4F images differ only in the arithmetic, named by the file (f32 or fixed).
$(BUILD)/realtime-mps2-an386-%.elf: $(RT_SOURCES) $(TRACE) $(LIB_M4F) mps2-an386.ld sections.ld | $(BUILD)
	$(CC) $(M4F_FLAGS) $(CFLAGS) -DFW_ARITHMETIC=$(if $(filter f32,$*),ALSM_ARITHMETIC_F32,ALSM_ARITHMETIC_FIXED) \
	  -DCORE_HZ=$(M4F_CORE_HZ) -DSYSTICK_HZ=$(MPS2_SYSTICK_HZ) \
	  realtime.c startup.c $(LIB_M4F) $(LIBS) $(LDFLAGS) -Tmps2-an386.ld -Wl,-Map=$@.map -o $@

$(BUILD)/realtime-microbit-fixed.elf: $(RT_SOURCES) $(TRACE) $(LIB_M0) microbit.ld sections.ld | $(BUILD)
	$(CC) $(M0_FLAGS) $(CFLAGS) -DFW_ARITHMETIC=ALSM_ARITHMETIC_FIXED \
	  -DCORE_HZ=$(M0_CORE_HZ) -DSYSTICK_HZ=$(MICROBIT_SYSTICK_HZ) \
	  realtime.c startup.c $(LIB_M0) $(LIBS) $(LDFLAGS) -Tmicrobit.ld -Wl,-Map=$@.map -o $@

QEMU_FLAGS  := -cpu cortex-m4 -nographic -semihosting-config enable=on,target=native -icount shift=0
run: $(IMAGES)
	$(QEMU) -machine mps2-an386 $(QEMU_FLAGS) -kernel $(BUILD)/mps2-an386-f32.elf
	$(QEMU) -machine mps2-an386 $(QEMU_FLAGS) -kernel $(BUILD)/mps2-an386-fixed.elf
	$(QEMU) -machine microbit -nographic -semihosting-config enable=on,target=native -icount shift=0 \
	  -kernel $(BUILD)/microbit-fixed.elf

run-realtime: $(RT_IMAGES)
	$(QEMU) -machine mps2-an386 $(QEMU_FLAGS) -kernel $(BUILD)/realtime-mps2-an386-f32.elf
	$(QEMU) -machine mps2-an386 $(QEMU_FLAGS) -kernel $(BUILD)/realtime-mps2-an386-fixed.elf
	$(QEMU) -machine microbit -nographic -semihosting-config enable=on,target=native -icount shift=0 \
	  -kernel $(BUILD)/realtime-microbit-fixed.elf

clean:
	rm -rf $(BUILD)

.PHONY: all run realtime run-realtime clean FORCE
