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

// Flat image for EEPROM: magic, version, id, frames, valid, n, mean[n], spread[n], CRC-16 over
// everything before it. Version 1 (firmware before boards of over 28 channels) always held 28 slots;
// it is still read, so a stored baseline survives the update (a band's v1 and v2 differ in that byte).
constexpr size_t kBaselineHeaderSize = 4 + 1 + 2 + 2 + 1 + 1;
constexpr size_t kBaselineV1Slots = 28;
constexpr size_t baseline_image_size(size_t n) { return kBaselineHeaderSize + 4 * n + 2; }
constexpr size_t kBaselineImageSize = baseline_image_size(wire::kMaxChannels);  // the largest image
constexpr size_t kBaselineV1ImageSize = baseline_image_size(kBaselineV1Slots);
size_t pack_baseline(const msg::Baseline& b, uint8_t* out);  // writes baseline_image_size(b.n) bytes
// `len` bytes of storage; false unless they hold an intact image of `expected_channels`.
bool unpack_baseline(const uint8_t* in, size_t len, uint8_t expected_channels, msg::Baseline& out);

}  // namespace tf
