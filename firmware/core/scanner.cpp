#include "scanner.hpp"

namespace tf {

void scan_board(Hal& hal, const BoardConfig& board, uint16_t settle_us, uint16_t* out) {
  if (board.n_banks == 0) {
    for (uint8_t ch = 0; ch < board.n_channels; ++ch) out[ch] = hal.read_input(board.sensors[ch].input);
    return;
  }
  for (uint8_t bank = 0; bank < board.n_banks; ++bank) {
    hal.select_bank(wire::kNoBank);  // break before make: never two sensors on one input
    hal.select_bank(bank);
    hal.delay_us(settle_us);
    for (uint8_t ch = 0; ch < board.n_channels; ++ch) {
      if (board.sensors[ch].bank == bank) out[ch] = hal.read_input(board.sensors[ch].input);
    }
  }
  hal.select_bank(wire::kNoBank);  // unpowered between scans: less self-heating, less current
}

}  // namespace tf
