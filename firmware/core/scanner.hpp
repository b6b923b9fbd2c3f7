// One scan of every channel in board order, break-before-make between banks.
#pragma once
#include <cstdint>

#include "board.hpp"
#include "hal.hpp"

namespace tf {

// Writes board.n_channels counts into out (indexed by channel).
void scan_board(Hal& hal, const BoardConfig& board, uint16_t settle_us, uint16_t* out);

}  // namespace tf
