// A band Device on a FakeHal, for the tests that drive it by commands and timer ticks.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "../core/device.hpp"
#include "fake_hal.hpp"

using Payload = std::vector<uint8_t>;

inline uint32_t u32_at(const Payload& p, size_t i) {
  return p[i] | p[i + 1] << 8 | p[i + 2] << 16 | static_cast<uint32_t>(p[i + 3]) << 24;
}
inline uint16_t u16_at(const Payload& p, size_t i) { return static_cast<uint16_t>(p[i] | p[i + 1] << 8); }

struct Rig {
  FakeHal hal;
  tf::Device dev{tf::band_board(), hal, {1, 0, 0}};
  // banked: reads with every bank off give the HAL's adc_off (DIAG's off reads), not bank 0's
  explicit Rig(bool banked = false) {
    hal.banked = banked;
    dev.begin();
    hal.take_frames();
  }
  std::vector<Payload> send(Payload cmd) {
    const auto f = command_frame(std::move(cmd));
    dev.on_rx(f.data(), f.size());
    return hal.take_frames();
  }
  uint32_t slots = 0;
  std::vector<Payload> tick(uint32_t n = 1) {
    slots += n;
    hal.now = hal.period_us * slots;  // timer fires on the period grid, whatever the scan took
    dev.on_scan_ticks(n);
    return hal.take_frames();
  }
};
