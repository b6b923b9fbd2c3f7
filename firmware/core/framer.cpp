#include "framer.hpp"

namespace tf {

size_t frame_payload(uint8_t* payload, size_t len, uint8_t* out, size_t cap) {
  const uint16_t crc = crc16_ccitt_false(payload, len);
  payload[len] = static_cast<uint8_t>(crc);
  payload[len + 1] = static_cast<uint8_t>(crc >> 8);
  if (cap == 0) return 0;
  const size_t n = cobs_encode(payload, len + 2, out, cap - 1);
  if (n == 0) return 0;
  out[n] = 0;
  return n + 1;
}

}  // namespace tf
