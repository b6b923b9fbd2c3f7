#include "diag.hpp"

namespace tf {
namespace {

constexpr uint16_t kSettleBandCounts = 2;

uint16_t settle_time_us(Hal& hal, const BoardConfig& board, uint8_t ch, uint16_t lo, uint16_t hi) {
  const auto& s = board.sensors[ch];
  hal.select_bank(wire::kNoBank);
  hal.delay_us(kDiagDischargeUs);
  const uint32_t t0 = hal.micros();
  hal.select_bank(s.bank);
  const uint16_t floor = lo > kSettleBandCounts ? lo - kSettleBandCounts : 0;
  const uint16_t ceil = hi + kSettleBandCounts;
  uint32_t elapsed = 0;
  while (elapsed < kSettleUsMax) {
    const uint16_t v = hal.read_input(s.input);
    if (v >= floor && v <= ceil) break;
    elapsed = hal.micros() - t0;
  }
  return static_cast<uint16_t>(elapsed < kSettleUsMax ? elapsed : kSettleUsMax);
}

}  // namespace

void run_diag(Hal& hal, const BoardConfig& board, uint8_t reads, uint8_t oversampling_after, msg::Diag& out) {
  const uint32_t t_start = hal.micros();
  out = msg::Diag{};
  out.n = board.n_channels;
  out.reads = reads;
  out.bits_and = 0xFFFF;
  for (uint8_t ch = 0; ch < board.n_channels; ++ch) {
    const uint8_t in = board.sensors[ch].input;
    if (in + 1 > out.n_inputs) out.n_inputs = static_cast<uint8_t>(in + 1);
  }
  hal.set_oversampling(1);  // single samples: averaging would hide the noise being measured

  hal.select_bank(wire::kNoBank);
  hal.delay_us(kDiagDischargeUs);
  for (uint8_t in = 0; in < out.n_inputs; ++in) out.off[in] = hal.read_input(in);

  for (uint8_t ch = 0; ch < board.n_channels; ++ch) {
    const auto& s = board.sensors[ch];
    hal.select_bank(wire::kNoBank);  // break before make
    hal.select_bank(s.bank);
    hal.delay_us(kDiagHoldUs);
    uint32_t sum = 0;
    uint16_t lo = 0xFFFF, hi = 0;
    for (uint8_t k = 0; k < reads; ++k) {
      const uint16_t v = hal.read_input(s.input);
      sum += v;
      lo = v < lo ? v : lo;
      hi = v > hi ? v : hi;
      out.bits_and &= v;
      out.bits_or |= v;
    }
    out.level[ch] = static_cast<uint16_t>((sum + reads / 2) / reads);
    out.lo[ch] = lo;
    out.hi[ch] = hi;
    const uint16_t settle = settle_time_us(hal, board, ch, lo, hi);
    if (settle > out.settle_us[s.input]) out.settle_us[s.input] = settle;
  }
  hal.select_bank(wire::kNoBank);
  out.rail = hal.read_rail();
  hal.set_oversampling(oversampling_after);
  out.elapsed_us = hal.micros() - t_start;
}

}  // namespace tf
