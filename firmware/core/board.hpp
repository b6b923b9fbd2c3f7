// What a board is: its channels, where each sits (bank, analog input, grid cell) and its limits.
#pragma once
#include <cstdint>

#include "messages.hpp"
#include "wire.hpp"

namespace tf {

struct BoardConfig {
  wire::DeviceKind kind;
  uint8_t n_channels;
  uint8_t n_banks;  // 0: every channel has its own input, no bank switching
  uint8_t grid_rows, grid_cols;
  msg::SensorPlace sensors[wire::kMaxChannels];  // indexed by channel (= wire order)
  uint16_t rate_min, rate_max, rate_default;
  uint16_t settle_us_default;
  uint8_t oversampling_default;
};

// Band: 28 FSRs on 14 inputs. Channel = grid row * 7 + col; rows 0-1 upper band (bank 0),
// rows 2-3 lower band (bank 1); input = (row % 2) * 7 + col, shared by the two banks.
const BoardConfig& band_board();
// Glove: 10 direct inputs. Row 0 = MCP flex sensors, row 1 = PIP potentiometers, thumb..little.
const BoardConfig& glove_board();

// Settle default: divider Thevenin resistance is at most 4.7 kOhm (FSR open), node capacitance
// about 2.2 nF (input filter + MOSFET + cable), tau = 10.3 us; 12-bit settling (half an LSB) needs
// ln(8192) = 9.0 tau = 93 us, rounded up to 100 us.
constexpr uint16_t kBandSettleUsDefault = 100;
constexpr uint16_t kSettleUsMax = 10000;
constexpr uint16_t kSaturationThreshold = 4080;  // counts: within 15 of the rail

bool oversampling_supported(uint8_t n);  // 1, 4, 8, 16, 32 (Teensy hardware averaging)

}  // namespace tf
