#include "cobs.hpp"

#include "crc16.hpp"

namespace tf {

size_t cobs_encode(const uint8_t* src, size_t len, uint8_t* dst, size_t dst_cap) {
  if (dst_cap < len + len / 254 + 1) return 0;
  size_t code_pos = 0, out = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < len; ++i) {
    if (src[i] == 0) {
      dst[code_pos] = code;
      code_pos = out++;
      code = 1;
    } else {
      dst[out++] = src[i];
      if (++code == 0xFF) {
        dst[code_pos] = code;
        code_pos = out++;
        code = 1;
      }
    }
  }
  dst[code_pos] = code;
  return out;
}

int cobs_decode(const uint8_t* src, size_t len, uint8_t* dst, size_t dst_cap) {
  size_t in = 0, out = 0;
  while (in < len) {
    const uint8_t code = src[in++];
    if (code == 0) return -1;
    for (uint8_t k = 1; k < code; ++k) {
      if (in >= len || src[in] == 0 || out >= dst_cap) return -1;
      dst[out++] = src[in++];
    }
    if (code != 0xFF && in < len) {
      if (out >= dst_cap) return -1;
      dst[out++] = 0;
    }
  }
  return static_cast<int>(out);
}

FrameStatus FrameSplitter::push(uint8_t byte) {
  if (byte != 0) {
    if (encoded_len_ < sizeof(encoded_)) {
      encoded_[encoded_len_++] = byte;
    } else {
      overflowed_ = true;
    }
    return FrameStatus::kNone;
  }
  const size_t n = encoded_len_;
  const bool overflowed = overflowed_;
  encoded_len_ = 0;
  overflowed_ = false;
  if (n == 0) return FrameStatus::kNone;  // back-to-back delimiters are idle filler
  if (overflowed) return FrameStatus::kTooLong;
  const int decoded = cobs_decode(encoded_, n, payload_, sizeof(payload_));
  if (decoded < 0) return FrameStatus::kBadCobs;
  if (decoded < 3) return FrameStatus::kTooShort;
  const size_t body = static_cast<size_t>(decoded) - 2;
  const uint16_t got = static_cast<uint16_t>(payload_[body] | (payload_[body + 1] << 8));
  if (crc16_ccitt_false(payload_, body) != got) return FrameStatus::kBadCrc;
  payload_len_ = body;
  return FrameStatus::kFrame;
}

}  // namespace tf
