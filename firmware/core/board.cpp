#include "board.hpp"

namespace tf {
namespace {

constexpr BoardConfig make_band() {
  BoardConfig b{};
  b.kind = wire::DeviceKind::kBand;
  b.n_channels = wire::kBandChannels;
  b.n_banks = 2;
  b.grid_rows = wire::kBandGridRows;
  b.grid_cols = wire::kBandGridCols;
  constexpr uint8_t cols = wire::kBandGridCols;
  for (uint8_t ch = 0; ch < wire::kBandChannels; ++ch) {
    const uint8_t row = ch / cols, col = ch % cols;
    b.sensors[ch] = {static_cast<uint8_t>(row / 2), static_cast<uint8_t>((row % 2) * cols + col), row, col};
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
  b.n_channels = wire::kGloveChannels;
  b.n_banks = 0;
  b.grid_rows = wire::kGloveGridRows;
  b.grid_cols = wire::kGloveGridCols;
  constexpr uint8_t cols = wire::kGloveGridCols;
  for (uint8_t ch = 0; ch < wire::kGloveChannels; ++ch) {
    b.sensors[ch] = {wire::kNoBank, ch, static_cast<uint8_t>(ch / cols), static_cast<uint8_t>(ch % cols)};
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
