#pragma once
#include <cstddef>
#include <cstdint>

namespace tf {
// CRC-32 (IEEE 802.3, zlib's crc32): reflected poly 0xEDB88320, init and xorout 0xFFFFFFFF.
// check("123456789") = 0xCBF43926. Pass the previous result as `crc` to continue over chunks.
uint32_t crc32_ieee(const uint8_t* data, size_t len, uint32_t crc = 0);
}  // namespace tf
