// The band firmware on QEMU mps2-an500: the same core as the Teensy, driven by SysTick and UARTs.
// Every 2 s it logs its stack high-water mark, so `make qemu-test` can report it.
#include <stdio.h>

#include "../../core/device.hpp"
#include "../../core/framer.hpp"
#include "qemu_hal.hpp"

extern "C" uint32_t stack_high_water_bytes();
extern "C" uint32_t stack_size_bytes();

namespace {
tf::qemu::QemuHal hal;
tf::Device device(tf::band_board(), hal, tf::kFirmwareVersion);
// the model's upload area and the step's arena (RAM is 4 MB here)
alignas(8) uint8_t model_area[1u << 20];
float model_arena[16384];

void log_stack() {
  tf::msg::Log l;
  l.level = static_cast<uint8_t>(tf::wire::LogLevel::kInfo);
  const int n =
      snprintf(l.text, sizeof(l.text), "stack_high_water=%lu stack_size=%lu feed_timeouts=%lu feed_retries=%lu",
               static_cast<unsigned long>(stack_high_water_bytes()), static_cast<unsigned long>(stack_size_bytes()),
               static_cast<unsigned long>(hal.feed_timeouts()), static_cast<unsigned long>(hal.feed_retries()));
  l.len = static_cast<uint8_t>(n > 0 ? n : 0);
  uint8_t frame[tf::kMaxFrame];
  const size_t len = tf::build_frame(l, frame, sizeof(frame));
  hal.host().write(frame, len);
}
}  // namespace

extern "C" void SysTick_Handler() { hal.on_systick(); }

int main() {
  hal.begin();
  device.model().attach(model_area, sizeof(model_area), model_arena, sizeof(model_arena) / sizeof(float));
  device.begin();
  uint32_t last_log = hal.micros();
  for (;;) {
    while (hal.host().rx_ready()) {
      const uint8_t b = hal.host().read();
      device.on_rx(&b, 1);
    }
    const uint32_t ticks = hal.take_ticks();
    if (ticks) device.on_scan_ticks(ticks);
    if (hal.micros() - last_log > 2000000u) {
      last_log = hal.micros();
      log_stack();
    }
  }
}
