// The core's TCN step on the Cortex-M7: model.fmgm and frames.f32 (n x inputs float32 counts) from
// QEMU's folder through semihosting, angles.f32 written back, and the instructions of each step
// counted with SysTick under `-icount shift=0` (one instruction = 1 ns of virtual time; SysTick runs
// on the 25 MHz processor clock, so one tick = 40 instructions). A loop of known length is counted
// the same way first, so the count is checked on every run. Summary on UART0; exit code 0 = ran.
#include <stdio.h>

#include "../../core/tcn_step.hpp"
#include "cmsdk_uart.hpp"
#include "semihost.hpp"

namespace {
tf::qemu::CmsdkUart uart(0x40004000);
volatile uint32_t& reg(uintptr_t a) { return *reinterpret_cast<volatile uint32_t*>(a); }
constexpr uintptr_t kSysTickCtrl = 0xE000E010, kSysTickLoad = 0xE000E014, kSysTickVal = 0xE000E018;
constexpr uint32_t kInstructionsPerTick = 1000000000u / 25000000u;

alignas(8) uint8_t g_blob[2u << 20];  // the upload area of this port: 2 MB of its 4 MB RAM
float g_arena[131072];                // room for an int8 blob widened (fast_arena_floats)
constexpr size_t kChunk = 64;
float g_frames[kChunk * tf::model::kMaxInputs], g_angles[kChunk * tf::model::kMaxOutputs];

uint32_t ticks_now() { return reg(kSysTickVal); }
uint32_t ticks_since(uint32_t start) { return (start - ticks_now()) & 0xFFFFFFu; }  // counts down, 24 bits

void print(const char* s) {
  for (; *s; ++s) uart.write(static_cast<uint8_t>(*s));
}

[[noreturn]] void fail(const char* why) {
  print("model image: ");
  print(why);
  print("\n");
  tf::qemu::semihost_exit(1);
}

// 2 instructions an iteration (subs, bne) plus the set-up: counted against what it must be.
__attribute__((noinline)) uint32_t count_known_loop(uint32_t iterations) {
  const uint32_t start = ticks_now();
  __asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(iterations)
      :
      : "cc");
  return ticks_since(start) * kInstructionsPerTick;
}
}  // namespace

int main() {
  uart.begin();
  reg(kSysTickLoad) = 0xFFFFFFu;
  reg(kSysTickVal) = 0;
  reg(kSysTickCtrl) = 5;  // processor clock, no interrupt, enabled
  char line[200];
  const uint32_t loop = count_known_loop(100000);
  snprintf(line, sizeof(line), "known loop: %lu instructions counted for 200000\n", static_cast<unsigned long>(loop));
  print(line);

  const int in = tf::qemu::semihost_open("model.fmgm", 1);
  if (in < 0) fail("cannot open model.fmgm");
  const size_t len = tf::qemu::semihost_read(in, g_blob, sizeof(g_blob));
  tf::qemu::semihost_close(in);
  tf::model::ModelView view;
  const auto err = tf::model::parse_blob(g_blob, len, view);
  if (err != tf::model::BlobError::kOk) fail(tf::model::blob_error_name(err));
  tf::model::TcnStepper stepper;
  if (!stepper.bind(view, g_arena, sizeof(g_arena) / sizeof(g_arena[0]))) fail("arena too small");

  const int frames = tf::qemu::semihost_open("frames.f32", 1);
  const int out = tf::qemu::semihost_open("angles.f32", 5);
  if (frames < 0 || out < 0) fail("cannot open frames.f32 or angles.f32");
  const size_t n_in = view.shape.inputs(), n_out = view.shape.outputs;
  uint32_t steps = 0, most = 0, least = 0xFFFFFFFFu;
  uint64_t total = 0;
  for (;;) {
    const size_t got =
        tf::qemu::semihost_read(frames, g_frames, kChunk * n_in * sizeof(float)) / (n_in * sizeof(float));
    if (got == 0) break;
    for (size_t i = 0; i < got; ++i) {
      const uint32_t start = ticks_now();
      stepper.step(g_frames + i * n_in, g_angles + i * n_out);
      const uint32_t instructions = ticks_since(start) * kInstructionsPerTick;
      total += instructions;
      most = instructions > most ? instructions : most;
      least = instructions < least ? instructions : least;
      ++steps;
    }
    if (!tf::qemu::semihost_write(out, g_angles, got * n_out * sizeof(float))) fail("cannot write angles.f32");
  }
  tf::qemu::semihost_close(frames);
  tf::qemu::semihost_close(out);
  snprintf(line, sizeof(line), "steps: %lu, instructions per step: mean %lu, min %lu, max %lu\n",
           static_cast<unsigned long>(steps), static_cast<unsigned long>(steps ? total / steps : 0),
           static_cast<unsigned long>(steps ? least : 0), static_cast<unsigned long>(most));
  print(line);
  tf::qemu::semihost_exit(0);
}
