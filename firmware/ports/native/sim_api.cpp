// C ABI over one simulated device (core + NativeHal), loaded by hil_sim with ctypes.
#include <cstring>
#include <new>
#include <vector>

#include "../../core/device.hpp"
#include "native_hal.hpp"

namespace {
// The band's model memory as a Teensy 4.1 port would set it aside: the upload area and the step's arena.
constexpr size_t kModelArea = 1u << 20, kModelArena = tf::kBandModelArenaFloats;

struct SimDevice {
  explicit SimDevice(const tf::BoardConfig& b) : board(b), hal(board), dev(board, hal, tf::kFirmwareVersion) {
    if (b.kind == tf::wire::DeviceKind::kBand) {
      dev.model().attach(reinterpret_cast<uint8_t*>(model_area), sizeof(model_area), arena, kModelArena);
    }
  }
  const tf::BoardConfig board;  // its own copy: a replayed board lives as long as its device
  tf::native::NativeHal hal;
  tf::Device dev;
  float model_area[kModelArea / sizeof(float)] = {};  // floats, so the blob starts 4-byte aligned
  float arena[kModelArena] = {};
  std::vector<float> flash_model;  // a model "compiled in" (sim://?model=), as make teensy MODEL= would
};
}  // namespace

extern "C" {

void* tf_sim_create(int kind) {
  const auto device_kind = static_cast<tf::wire::DeviceKind>(kind);  // hil_sim passes the wire value
  const tf::BoardConfig& board = device_kind == tf::wire::DeviceKind::kGlove ? tf::glove_board() : tf::band_board();
  return new (std::nothrow) SimDevice(board);
}

// A band of another shape (a replayed recording's device): n channels on a rows x cols grid, each
// channel's place as 4 bytes (bank or 0xFF, analog input, row, col). nullptr if the shape is not one
// the core can run: over kMaxChannels, a grid that is not n cells, a place off the grid or its banks,
// two channels on one cell or on one input and bank, or rates outside 1 <= min <= default <= max <= 1000.
void* tf_sim_create_band(uint8_t n, uint8_t n_banks, uint8_t rows, uint8_t cols, const uint8_t* places,
                         uint16_t rate_min, uint16_t rate_max, uint16_t rate_default) {
  if (n == 0 || n > tf::wire::kMaxChannels || rows * cols != n) return nullptr;
  if (!(1 <= rate_min && rate_min <= rate_default && rate_default <= rate_max && rate_max <= 1000)) return nullptr;
  tf::BoardConfig b = tf::band_board();
  b.n_channels = n;
  b.n_banks = n_banks;
  b.grid_rows = rows;
  b.grid_cols = cols;
  b.rate_min = rate_min;
  b.rate_max = rate_max;
  b.rate_default = rate_default;
  bool taken[tf::wire::kMaxChannels] = {};
  for (uint8_t ch = 0; ch < n; ++ch) {
    const tf::msg::SensorPlace p{places[4 * ch], places[4 * ch + 1], places[4 * ch + 2], places[4 * ch + 3]};
    const bool bank_ok = n_banks == 0 ? p.bank == tf::wire::kNoBank : p.bank < n_banks;
    if (!bank_ok || p.input >= tf::wire::kMaxChannels || p.row >= rows || p.col >= cols) return nullptr;
    if (taken[p.row * cols + p.col]) return nullptr;
    taken[p.row * cols + p.col] = true;
    for (uint8_t other = 0; other < ch; ++other) {  // one input reads one sensor at a time
      if (b.sensors[other].input == p.input && b.sensors[other].bank == p.bank) return nullptr;
    }
    b.sensors[ch] = p;
  }
  return new (std::nothrow) SimDevice(b);
}

void tf_sim_destroy(void* h) { delete static_cast<SimDevice*>(h); }

void tf_sim_begin(void* h) { static_cast<SimDevice*>(h)->dev.begin(); }

// Returns 0, or the NAK the band would give for it: code << 24 | low 24 bits of the detail.
uint32_t tf_sim_use_flash_model(void* h, const uint8_t* data, size_t len) {
  auto& s = *static_cast<SimDevice*>(h);
  s.flash_model.assign(len / sizeof(float) + 1, 0.0f);
  std::memcpy(s.flash_model.data(), data, len);
  const auto r = s.dev.model().use_builtin(reinterpret_cast<const uint8_t*>(s.flash_model.data()), len, s.dev.board());
  return r.ok ? 0u : static_cast<uint32_t>(r.code) << 24 | (r.value & 0xFFFFFFu);
}

int tf_sim_load_storage(void* h, const uint8_t* data, size_t len) {
  return static_cast<SimDevice*>(h)->hal.load_storage(data, len) ? 0 : -1;
}

size_t tf_sim_storage(void* h, uint8_t* out, size_t cap) {
  auto& hal = static_cast<SimDevice*>(h)->hal;
  const size_t n = hal.storage_size() < cap ? hal.storage_size() : cap;
  std::memcpy(out, hal.storage(), n);
  return n;
}

void tf_sim_set_link(void* h, int kind, uint32_t bytes_per_s) {
  static_cast<SimDevice*>(h)->hal.set_link({static_cast<tf::wire::LinkKind>(kind), bytes_per_s});
}

void tf_sim_set_tx_capacity(void* h, size_t n) { static_cast<SimDevice*>(h)->hal.set_tx_capacity(n); }
void tf_sim_set_conversion_ns(void* h, uint32_t ns) { static_cast<SimDevice*>(h)->hal.set_conversion_ns(ns); }

// volts and tau_us are n-long arrays indexed by channel.
void tf_sim_set_sensors(void* h, const double* volts, const double* tau_us, size_t n) {
  auto& hal = static_cast<SimDevice*>(h)->hal;
  for (size_t i = 0; i < n && i < tf::wire::kMaxChannels; ++i) {
    hal.set_sensor(static_cast<uint8_t>(i), volts[i], tau_us[i]);
  }
}

// hw= faults of the circuit: the bank whose MOSFET is stuck on (-1: none), per-sample noise (V rms).
void tf_sim_set_stuck_bank(void* h, int bank) {
  static_cast<SimDevice*>(h)->hal.set_stuck_bank(bank < 0 ? tf::wire::kNoBank : static_cast<uint8_t>(bank));
}
void tf_sim_set_read_noise(void* h, const double* volts_rms, size_t n, uint64_t seed) {
  auto& hal = static_cast<SimDevice*>(h)->hal;
  hal.seed_noise(seed);
  for (size_t i = 0; i < n && i < tf::wire::kMaxChannels; ++i)
    hal.set_read_noise(static_cast<uint8_t>(i), volts_rms[i]);
}

void tf_sim_rx(void* h, const uint8_t* data, size_t len) { static_cast<SimDevice*>(h)->dev.on_rx(data, len); }

// Advances the virtual clock by us, firing the scan timer on its period grid like an ISR would:
// a scan that ran past the next slot makes the loop see several elapsed ticks at once.
// Returns the number of timer wake-ups served.
uint32_t tf_sim_advance_ns(void* h, uint64_t ns) {
  auto& s = *static_cast<SimDevice*>(h);
  const uint64_t end = s.hal.now_ns() + ns;
  uint32_t scans = 0;
  while (s.hal.period_us() != 0 && s.hal.next_tick_ns() <= end) {
    const uint64_t period_ns = static_cast<uint64_t>(s.hal.period_us()) * 1000;
    if (s.hal.now_ns() < s.hal.next_tick_ns()) s.hal.set_now_ns(s.hal.next_tick_ns());
    uint32_t ticks = 0;
    uint64_t next = s.hal.next_tick_ns();
    while (next <= s.hal.now_ns()) {
      next += period_ns;
      ++ticks;
    }
    s.hal.set_next_tick_ns(next);
    s.dev.on_scan_ticks(ticks);
    ++scans;
  }
  if (s.hal.now_ns() < end) s.hal.set_now_ns(end);
  return scans;
}

size_t tf_sim_take_tx(void* h, uint8_t* out, size_t cap) { return static_cast<SimDevice*>(h)->hal.take_tx(out, cap); }
size_t tf_sim_tx_pending(void* h) { return static_cast<SimDevice*>(h)->hal.tx_pending(); }
uint64_t tf_sim_next_tick_ns(void* h) { return static_cast<SimDevice*>(h)->hal.next_tick_ns(); }
uint64_t tf_sim_now_ns(void* h) { return static_cast<SimDevice*>(h)->hal.now_ns(); }
uint32_t tf_sim_period_us(void* h) { return static_cast<SimDevice*>(h)->hal.period_us(); }
int tf_sim_streaming(void* h) { return static_cast<SimDevice*>(h)->dev.streaming() ? 1 : 0; }

// stats: frames_scanned, frames_sent, frames_dropped, scan_overruns, rx_frames, rx_crc_errors,
// rx_framing_errors, rx_rejected.
void tf_sim_stats(void* h, uint32_t* out8) {
  const auto& st = static_cast<SimDevice*>(h)->dev.stats();
  const uint32_t v[8] = {st.frames_scanned, st.frames_sent,   st.frames_dropped,    st.scan_overruns,
                         st.rx_frames,      st.rx_crc_errors, st.rx_framing_errors, st.rx_rejected};
  std::memcpy(out8, v, sizeof(v));
}

void tf_sim_last_raw(void* h, uint16_t* out) {
  auto& s = *static_cast<SimDevice*>(h);
  std::memcpy(out, s.dev.last_raw(), sizeof(uint16_t) * tf::wire::kMaxChannels);
}

}  // extern "C"
