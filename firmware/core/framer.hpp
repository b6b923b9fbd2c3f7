// Message -> wire bytes: `type | body | crc16` COBS-encoded, then one 0x00.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bytes.hpp"
#include "cobs.hpp"
#include "crc16.hpp"

namespace tf {

constexpr size_t kMaxFrame = wire::kMaxEncoded + 1;

// Appends CRC to payload[0..len) (payload needs 2 spare bytes) and COBS-frames it into out.
size_t frame_payload(uint8_t* payload, size_t len, uint8_t* out, size_t cap);

template <class Message>
size_t build_frame(const Message& m, uint8_t* out, size_t cap) {
  uint8_t payload[wire::kMaxPayload];
  ByteWriter w(payload, sizeof(payload) - 2);
  encode(m, w);
  if (!w.ok()) return 0;
  return frame_payload(payload, w.size(), out, cap);
}

}  // namespace tf
