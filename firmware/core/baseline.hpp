// Relaxed-muscle baseline: capture over N frames with a movement check, stored with a CRC.
#pragma once
#include <cstddef>
#include <cstdint>

#include "messages.hpp"

namespace tf {

class BaselineCapture {
 public:
  void begin(uint16_t frames, uint16_t max_spread, uint8_t n_channels);
  bool active() const { return remaining_ > 0; }
  // Adds one frame; returns true when the capture has just finished.
  bool add(const uint16_t* raw);
  // After finishing: true if every channel's peak-to-peak spread is within the limit.
  bool accepted(uint8_t& worst_channel, uint16_t& worst_spread) const;
  void result(msg::Baseline& out) const;  // mean and spread; id and valid left to the caller
  void cancel() { remaining_ = 0; }

 private:
  uint32_t sum_[wire::kMaxChannels] = {};
  uint16_t min_[wire::kMaxChannels] = {};
  uint16_t max_[wire::kMaxChannels] = {};
  uint16_t frames_ = 0, remaining_ = 0, max_spread_ = 0;
  uint8_t n_ = 0;
};

// Flat image for EEPROM: magic, version, the baseline, CRC-16 over everything before it.
constexpr size_t kBaselineImageSize = 4 + 1 + 2 + 2 + 1 + 1 + 4 * wire::kMaxChannels + 2;
size_t pack_baseline(const msg::Baseline& b, uint8_t* out);
bool unpack_baseline(const uint8_t* in, uint8_t expected_channels, msg::Baseline& out);

}  // namespace tf
