// Host-side Hal: a virtual clock, an RC model of the shared analog inputs, and a bounded TX queue.
// Physics (sensor voltages), real time and link faults live in hil_sim (Python); this file only
// gives the core what a Teensy would.
#pragma once
#include <cstddef>
#include <cstdint>

#include "../../core/board.hpp"
#include "../../core/hal.hpp"
#include "../../core/baseline.hpp"
#include "../../core/ram_storage.hpp"

namespace tf::native {

constexpr size_t kTxCapacityMax = 1 << 16;
constexpr double kVref = 3.3;

class NativeHal final : public Hal {
 public:
  explicit NativeHal(const BoardConfig& board);

  // Hal
  uint32_t micros() override { return static_cast<uint32_t>(now_ns_ / 1000); }
  void delay_us(uint32_t us) override { now_ns_ += static_cast<uint64_t>(us) * 1000; }
  void select_bank(uint8_t bank) override;
  void set_oversampling(uint8_t n) override { oversampling_ = n ? n : 1; }
  uint16_t read_input(uint8_t input) override;
  uint16_t read_rail() override { return wire::kAdcMax; }
  size_t link_space() override { return tx_capacity_ - tx_len_; }
  void link_write(const uint8_t* data, size_t len) override;
  LinkInfo link_info() override { return link_; }
  void set_scan_period_us(uint32_t period_us) override;
  bool storage_read(uint8_t* data, size_t len) override;
  bool storage_write(const uint8_t* data, size_t len) override;

  // Simulation side
  void set_sensor(uint8_t channel, double volts, double tau_us);
  // A hand-built band's faults that live in the circuit rather than in a sensor (hil_sim's hw=):
  // a bank whose MOSFET conducts whatever its gate says (kNoBank: none), and per-sample noise
  // on a channel (volts rms: a loose crimp or a broken shield), from a seeded generator.
  void set_stuck_bank(uint8_t bank);
  void set_read_noise(uint8_t channel, double volts_rms);
  void seed_noise(uint64_t seed) { rng_ = seed | 1; }
  void set_link(LinkInfo link) { link_ = link; }
  void set_tx_capacity(size_t n) { tx_capacity_ = n < kTxCapacityMax ? n : kTxCapacityMax; }
  void set_conversion_ns(uint32_t ns) { conversion_ns_ = ns; }
  size_t take_tx(uint8_t* out, size_t cap);
  size_t tx_pending() const { return tx_len_; }
  uint64_t now_ns() const { return now_ns_; }
  void set_now_ns(uint64_t ns) { now_ns_ = ns; }
  uint32_t period_us() const { return period_us_; }
  uint64_t next_tick_ns() const { return next_tick_ns_; }
  void set_next_tick_ns(uint64_t ns) { next_tick_ns_ = ns; }
  size_t storage_size() const { return storage_.size(); }
  const uint8_t* storage() const { return storage_.data(); }
  bool load_storage(const uint8_t* data, size_t len);

 private:
  double node_volts(uint8_t input) const;
  double gaussian();

  const BoardConfig& board_;
  uint64_t now_ns_ = 0;
  uint64_t next_tick_ns_ = 0;
  uint32_t period_us_ = 0;
  uint8_t bank_ = wire::kNoBank;
  uint8_t oversampling_ = 1;
  uint32_t conversion_ns_ = 1500;  // per sample; hardware averaging multiplies it
  // Per analog input: voltage at the last switch, when it switched, and which channel drives it.
  double node_start_v_[wire::kMaxChannels] = {};
  uint64_t node_switch_ns_[wire::kMaxChannels] = {};
  int8_t node_driver_[wire::kMaxChannels] = {};
  int8_t node_stuck_[wire::kMaxChannels] = {};  // the stuck bank's sensor on that input, or -1
  uint8_t stuck_bank_ = wire::kNoBank;
  double read_noise_v_[wire::kMaxChannels] = {};
  uint64_t rng_ = 0x9E3779B97F4A7C15ull;
  double target_v_[wire::kMaxChannels] = {};
  double tau_us_[wire::kMaxChannels] = {};
  uint8_t tx_[kTxCapacityMax];
  size_t tx_len_ = 0;
  size_t tx_capacity_ = 4096;
  LinkInfo link_{wire::LinkKind::kUsb, 1000000};
  RamStorage<kBaselineImageSize> storage_;
};

}  // namespace tf::native
