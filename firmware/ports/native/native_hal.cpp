#include "native_hal.hpp"

#include <cmath>
#include <cstring>

namespace tf::native {
namespace {
constexpr double kUnpoweredTauUs = 10.3;  // 4.7 kOhm pull-down x 2.2 nF node
constexpr double kPullDownOhm = 4700.0;

// A divider's voltage as the sensor's conductance (S): v = Vref G R / (1 + G R) with R the pull-down.
double conductance(double volts) {
  const double v = volts < kVref - 1e-6 ? volts : kVref - 1e-6;
  return v > 0 ? v / (kPullDownOhm * (kVref - v)) : 0.0;
}
}  // namespace

NativeHal::NativeHal(const BoardConfig& board) : board_(board) {
  for (auto& d : node_driver_) d = -1;
  for (auto& d : node_stuck_) d = -1;
  for (auto& t : tau_us_) t = kUnpoweredTauUs;
}

double NativeHal::node_volts(uint8_t input) const {
  const int8_t ch = node_driver_[input], stuck = node_stuck_[input];
  double target = ch >= 0 ? target_v_[ch] : 0.0;
  double tau = ch >= 0 ? tau_us_[ch] : kUnpoweredTauUs;
  if (stuck >= 0 && stuck != ch) {  // two sensors in parallel on one divider
    const double g = conductance(target_v_[stuck]) + (ch >= 0 ? conductance(target_v_[ch]) : 0.0);
    target = kVref * g * kPullDownOhm / (1.0 + g * kPullDownOhm);
    tau = kUnpoweredTauUs / (1.0 + g * kPullDownOhm);
  }
  const double dt_us = static_cast<double>(now_ns_ - node_switch_ns_[input]) / 1000.0;
  return target + (node_start_v_[input] - target) * std::exp(-dt_us / tau);
}

void NativeHal::select_bank(uint8_t bank) {
  // Each input node keeps its voltage and starts relaxing toward the newly powered sensor.
  for (uint8_t in = 0; in < wire::kMaxChannels; ++in) {
    node_start_v_[in] = node_volts(in);
    node_switch_ns_[in] = now_ns_;
    node_driver_[in] = -1;
    node_stuck_[in] = -1;
  }
  bank_ = bank;
  for (uint8_t ch = 0; ch < board_.n_channels; ++ch) {
    const auto& s = board_.sensors[ch];
    if (s.bank == bank || s.bank == wire::kNoBank) node_driver_[s.input] = static_cast<int8_t>(ch);
    if (stuck_bank_ != wire::kNoBank && s.bank == stuck_bank_) node_stuck_[s.input] = static_cast<int8_t>(ch);
  }
}

uint16_t NativeHal::read_input(uint8_t input) {
  now_ns_ += static_cast<uint64_t>(conversion_ns_) * oversampling_;
  if (board_.n_banks == 0 && node_driver_[input] < 0) select_bank(wire::kNoBank);
  double v = node_volts(input);
  const int8_t ch = node_driver_[input] >= 0 ? node_driver_[input] : node_stuck_[input];
  if (ch >= 0 && read_noise_v_[ch] > 0) v += read_noise_v_[ch] * gaussian();
  const double counts = std::round(v / kVref * wire::kAdcMax);
  if (counts <= 0) return 0;
  if (counts >= wire::kAdcMax) return wire::kAdcMax;
  return static_cast<uint16_t>(counts);
}

void NativeHal::link_write(const uint8_t* data, size_t len) {
  const size_t n = len < link_space() ? len : link_space();
  std::memcpy(tx_ + tx_len_, data, n);
  tx_len_ += n;
}

size_t NativeHal::take_tx(uint8_t* out, size_t cap) {
  const size_t n = cap < tx_len_ ? cap : tx_len_;
  std::memcpy(out, tx_, n);
  std::memmove(tx_, tx_ + n, tx_len_ - n);
  tx_len_ -= n;
  return n;
}

void NativeHal::set_scan_period_us(uint32_t period_us) {
  if (period_us != 0 && period_us != period_us_) next_tick_ns_ = now_ns_ + static_cast<uint64_t>(period_us) * 1000;
  period_us_ = period_us;
}

void NativeHal::set_sensor(uint8_t channel, double volts, double tau_us) {
  if (channel >= board_.n_channels) return;
  target_v_[channel] = volts;
  tau_us_[channel] = tau_us > 0.01 ? tau_us : 0.01;
}

void NativeHal::set_stuck_bank(uint8_t bank) {
  stuck_bank_ = bank;
  select_bank(bank_);
}

void NativeHal::set_read_noise(uint8_t channel, double volts_rms) {
  if (channel < board_.n_channels) read_noise_v_[channel] = volts_rms > 0 ? volts_rms : 0.0;
}

double NativeHal::gaussian() {  // xorshift64, Box-Muller: deterministic for a seed
  auto uniform = [this] {
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 7;
    rng_ ^= rng_ << 17;
    return (static_cast<double>(rng_ >> 11) + 0.5) / 9007199254740992.0;
  };
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

bool NativeHal::storage_read(uint8_t* data, size_t len) { return storage_.read(data, len); }

bool NativeHal::storage_write(const uint8_t* data, size_t len) { return storage_.write(data, len); }

bool NativeHal::load_storage(const uint8_t* data, size_t len) { return storage_write(data, len); }

}  // namespace tf::native
