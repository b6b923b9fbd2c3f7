// Teensy 4.1 entry point: the loop moves link bytes into the core and hands it the timer's ticks.
#include <Arduino.h>

#include "../../core/device.hpp"
#include "teensy_hal.hpp"

namespace {
#if defined(TELEFMG_GLOVE)
const tf::BoardConfig& board = tf::glove_board();
#else
const tf::BoardConfig& board = tf::band_board();
#endif
tf::teensy::TeensyHal hal(board);
tf::Device device(board, hal, tf::kFirmwareVersion);

#if !defined(TELEFMG_GLOVE)
// The model's upload area in RAM2 (OCRAM, 512 KB; the USB and serial buffers take the rest) and the
// step's arena in the fast DTCM. An upload over 384 KB (the shipped model as float32: 600 KB) is
// refused with MODEL_TOO_LARGE; int8 (158 KB) fits, and a model compiled into flash has no limit here.
// The arena (320 KB) has room for the shipped int8 model's matrices widened to int16 (fast_arena_floats:
// 317 KB), read from DTCM each step instead of flash; a bigger model runs its int8 rows in place.
DMAMEM alignas(8) uint8_t model_area[384u * 1024u];
float model_arena[tf::kBandModelArenaFloats];
#endif
#if defined(TELEFMG_BUILTIN_MODEL)  // make teensy MODEL=FILE.fmgm (builtin_model.S)
extern "C" const uint8_t telefmg_builtin_model[], telefmg_builtin_model_end[];
#endif

void on_rx(const uint8_t* data, size_t len, void*) { device.on_rx(data, len); }
}  // namespace

void setup() {
  hal.begin();
#if !defined(TELEFMG_GLOVE)
  device.model().attach(model_area, sizeof(model_area), model_arena, sizeof(model_arena) / sizeof(float));
#endif
#if defined(TELEFMG_BUILTIN_MODEL)  // refused (wrong grid, rate or arena): INFO says no model, as without one
  device.model().use_builtin(telefmg_builtin_model,
                             static_cast<size_t>(telefmg_builtin_model_end - telefmg_builtin_model), board);
#endif
  device.begin();
}

void loop() {
  hal.poll_links(on_rx, nullptr);
  const uint32_t ticks = hal.take_ticks();
  if (ticks) device.on_scan_ticks(ticks);
}
