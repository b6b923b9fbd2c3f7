// DIAG: the band's inputs measured with no person involved, for a hand-built band's bring-up.
#pragma once
#include <cstdint>

#include "board.hpp"
#include "hal.hpp"
#include "messages.hpp"

namespace tf {

constexpr uint8_t kDiagReadsMin = 4, kDiagReadsMax = 64, kDiagReadsDefault = 32;
// Every bank off this long before the off reads and before each settle measurement: the node
// discharges through its 4.7 kOhm pull-down (tau 10.3 us) to well under half an LSB.
constexpr uint16_t kDiagDischargeUs = 500;
// Each channel's bank alone this long before its samples: any sound input has settled long before.
constexpr uint16_t kDiagHoldUs = 2000;

// For each analog input: its reading with every bank off; for each channel: `reads` samples with
// its bank alone, settled (mean, lowest, highest); for each input the time from powering a bank
// until the reading stays within the channel's own sample range (+-2 counts), the longest of its
// banks, capped at kSettleUsMax; the AND and OR of every sample's bits; the ADC's reference.
// Takes about n_channels x (kDiagDischargeUs + kDiagHoldUs + settle) us; leaves every bank off
// and the oversampling at `oversampling_after`.
void run_diag(Hal& hal, const BoardConfig& board, uint8_t reads, uint8_t oversampling_after, msg::Diag& out);

}  // namespace tf
