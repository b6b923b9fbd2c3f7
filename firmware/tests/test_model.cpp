#include <doctest/doctest.h>

#include <cstring>
#include <vector>

#include "../core/bytes.hpp"
#include "../core/crc32.hpp"
#include "../core/model_blob.hpp"
#include "../core/tcn_step.hpp"

using tf::model::BlobError;

TEST_CASE("crc32 IEEE check value of 123456789 is 0xCBF43926, and chunks continue") {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(tf::crc32_ieee(check, sizeof(check)) == 0xCBF43926u);
  CHECK(tf::crc32_ieee(check + 4, 5, tf::crc32_ieee(check, 4)) == 0xCBF43926u);
}

namespace {
// A 2x2 grid, one conv channel, 4 features, kernel 3, dilation 2, 4 outputs, wired so that
// angles(t) = counts(t) + counts(t - 4): the encoder passes the map through, the block's only
// weight is its oldest tap, the head is the identity.
struct TinyBlob {
  alignas(8) uint8_t bytes[2048] = {};
  size_t len = 0;

  TinyBlob() {
    tf::ByteWriter h(bytes, tf::model::kHeaderBytes);
    for (uint8_t m : tf::model::kMagic) h.u8(m);
    h.u16(tf::model::kBlobVersion);
    h.u16(tf::model::kHeaderBytes);
    std::vector<float> f;
    auto add = [&f](size_t n, float v) { f.insert(f.end(), n, v); };
    add(4, 1.0f);                                                   // in_scale
    add(4, 0.0f);                                                   // in_offset
    for (int i = 0; i < 9; ++i) f.push_back(i == 4 ? 1.0f : 0.0f);  // conv1: centre tap
    add(1, 0.0f);
    add(2 * (9 + 1), 0.0f);  // conv2, conv3: nothing (the residual keeps conv1's map)
    for (int o = 0; o < 4; ++o)
      for (int j = 0; j < 4; ++j) f.push_back(o == j ? 1.0f : 0.0f);  // projection: identity
    add(4, 0.0f);
    for (int o = 0; o < 4; ++o)  // taps [out][tap][in]: identity on tap 0 (4 frames back)
      for (int t = 0; t < 3; ++t)
        for (int j = 0; j < 4; ++j) f.push_back(t == 0 && o == j ? 1.0f : 0.0f);
    add(4, 0.0f);
    for (int o = 0; o < 4; ++o)
      for (int j = 0; j < 4; ++j) f.push_back(o == j ? 1.0f : 0.0f);  // head: identity
    add(4, 0.0f);
    len = tf::model::kHeaderBytes + f.size() * 4 + 4;
    h.u32(static_cast<uint32_t>(len));
    h.u32(0xC0FFEE01u);                                                              // model id
    h.u32(40000);                                                                    // 40 Hz
    const uint8_t shape[] = {2, 2, 0, 1, 4, 0, 3, 1, 2, 0, 0, 0, 0, 0, 0, 0, 4, 0};  // rows .. weight type
    for (uint8_t b : shape) h.u8(b);
    std::memcpy(bytes + tf::model::kHeaderBytes, f.data(), f.size() * 4);
    seal();
  }
  void seal() {
    const uint32_t crc = tf::crc32_ieee(bytes, len - 4);
    tf::ByteWriter(bytes + len - 4, 4).u32(crc);
  }
};
}  // namespace

TEST_CASE("a model blob parses in place, and its step looks back exactly (kernel - 1) x dilation frames") {
  TinyBlob blob;
  tf::model::ModelView view;
  REQUIRE(tf::model::parse_blob(blob.bytes, blob.len, view) == BlobError::kOk);
  CHECK(view.shape.model_id == 0xC0FFEE01u);
  CHECK(view.shape.rate_mhz == 40000u);
  CHECK(view.w.in_scale == reinterpret_cast<const float*>(blob.bytes + tf::model::kHeaderBytes));  // no copy
  float arena[128];
  tf::model::TcnStepper step;
  CHECK_FALSE(step.bind(view, arena, tf::model::arena_floats(view.shape) - 1));
  REQUIRE(step.bind(view, arena, sizeof(arena) / sizeof(arena[0])));
  for (int t = 0; t < 12; ++t) {
    float counts[4], angles[4];
    for (int i = 0; i < 4; ++i) counts[i] = static_cast<float>(10 * t + i);
    step.step(counts, angles);
    for (int i = 0; i < 4; ++i) CHECK(angles[i] == counts[i] + (t >= 4 ? static_cast<float>(10 * (t - 4) + i) : 0.0f));
  }
  step.reset();  // history gone: the first frame again sees zeros behind it
  const float counts[4] = {1, 2, 3, 4};
  float angles[4];
  step.step(counts, angles);
  CHECK(angles[3] == 4.0f);
}

TEST_CASE("a damaged or foreign blob is refused with its reason") {
  tf::model::ModelView view;
  SUBCASE("truncated") {
    TinyBlob b;
    CHECK(tf::model::parse_blob(b.bytes, b.len - 1, view) == BlobError::kTooShort);
    CHECK(tf::model::parse_blob(b.bytes, 20, view) == BlobError::kTooShort);
  }
  SUBCASE("magic") {
    TinyBlob b;
    b.bytes[0] = 'X';
    CHECK(tf::model::parse_blob(b.bytes, b.len, view) == BlobError::kBadMagic);
  }
  SUBCASE("version") {
    TinyBlob b;
    b.bytes[4] = 2;
    b.seal();
    CHECK(tf::model::parse_blob(b.bytes, b.len, view) == BlobError::kBadVersion);
  }
  SUBCASE("one flipped bit") {
    TinyBlob b;
    b.bytes[100] ^= 0x10;
    CHECK(tf::model::parse_blob(b.bytes, b.len, view) == BlobError::kBadCrc);
  }
  SUBCASE("a shape that does not match the size") {
    TinyBlob b;
    b.bytes[36] = 5;  // five outputs, sized for four
    b.seal();
    CHECK(tf::model::parse_blob(b.bytes, b.len, view) == BlobError::kBadShape);
  }
  SUBCASE("a grid over the limit") {
    TinyBlob b;
    b.bytes[20] = 9;
    b.bytes[21] = 8;  // 72 cells
    b.seal();
    CHECK(tf::model::parse_blob(b.bytes, b.len, view) == BlobError::kBadShape);
  }
  SUBCASE("not on a 4-byte boundary") {
    alignas(8) static uint8_t shifted[2056];
    TinyBlob b;
    std::memcpy(shifted + 1, b.bytes, b.len);
    CHECK(tf::model::parse_blob(shifted + 1, b.len, view) == BlobError::kMisaligned);
  }
  CHECK(std::strcmp(tf::model::blob_error_name(BlobError::kBadCrc), "bad_crc") == 0);
}
