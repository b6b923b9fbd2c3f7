#include "board.hpp"

namespace tf {
namespace {

constexpr BoardConfig make_band() {
  BoardConfig b{};
  b.kind = wire::DeviceKind::kBand;
  b.n_channels = 28;
  b.n_banks = 2;
  b.grid_rows = 4;
  b.grid_cols = 7;
  for (uint8_t ch = 0; ch < 28; ++ch) {
    const uint8_t row = ch / 7, col = ch % 7;
    b.sensors[ch] = {static_cast<uint8_t>(row / 2), static_cast<uint8_t>((row % 2) * 7 + col), row, col};
  }
  b.rate_min = 1;
  b.rate_max = 1000;
  b.rate_default = 40;
  b.settle_us_default = kBandSettleUsDefault;
  b.oversampling_default = 4;
  return b;
}

constexpr BoardConfig make_glove() {
  BoardConfig b{};
  b.kind = wire::DeviceKind::kGlove;
  b.n_channels = 10;
  b.n_banks = 0;
  b.grid_rows = 2;
  b.grid_cols = 5;
  for (uint8_t ch = 0; ch < 10; ++ch) {
    b.sensors[ch] = {wire::kNoBank, ch, static_cast<uint8_t>(ch / 5), static_cast<uint8_t>(ch % 5)};
  }
  b.rate_min = 1;
  b.rate_max = 1000;
  b.rate_default = 40;
  b.settle_us_default = 0;
  b.oversampling_default = 4;
  return b;
}

constexpr BoardConfig kBand = make_band();
constexpr BoardConfig kGlove = make_glove();

}  // namespace

const BoardConfig& band_board() { return kBand; }
const BoardConfig& glove_board() { return kGlove; }

bool oversampling_supported(uint8_t n) { return n == 1 || n == 4 || n == 8 || n == 16 || n == 32; }

}  // namespace tf
