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
// weight is its oldest tap, the head is the identity. With int8 weights the projection and the taps
// are int8 (127, row scale 1/127), the rest float.
struct TinyBlob {
  alignas(8) uint8_t bytes[2048] = {};
  size_t len = 0;

  explicit TinyBlob(bool int8 = false) {
    tf::ByteWriter h(bytes, tf::model::kHeaderBytes);
    for (uint8_t m : tf::model::kMagic) h.u8(m);
    h.u16(tf::model::kBlobVersion);
    h.u16(tf::model::kHeaderBytes);
    std::vector<uint8_t> p;
    auto add = [&p](size_t n, float v) {
      for (size_t i = 0; i < n; ++i) {
        uint8_t b[4];
        std::memcpy(b, &v, 4);
        p.insert(p.end(), b, b + 4);
      }
    };
    // a [rows][cols] matrix whose entry is one where `one(row, col)`: float, or int8 then row scales
    auto matrix = [&](size_t rows, size_t cols, auto one) {
      for (size_t r = 0; r < rows; ++r)
        for (size_t c = 0; c < cols; ++c) {
          if (int8)
            p.push_back(one(r, c) ? 127 : 0);
          else
            add(1, one(r, c) ? 1.0f : 0.0f);
        }
      if (int8) add(rows, 1.0f / 127.0f);
    };
    add(4, 1.0f);                                              // in_scale
    add(4, 0.0f);                                              // in_offset
    for (int i = 0; i < 9; ++i) add(1, i == 4 ? 1.0f : 0.0f);  // conv1: centre tap
    add(1, 0.0f);
    add(2 * (9 + 1), 0.0f);                                   // conv2, conv3: nothing (the residual keeps conv1's map)
    matrix(4, 4, [](size_t o, size_t j) { return o == j; });  // projection: identity
    add(4, 0.0f);
    matrix(4, 12, [](size_t o, size_t tj) { return tj / 4 == 0 && o == tj % 4; });  // [out][tap][in]: tap 0 (4 back)
    add(4, 0.0f);
    for (int o = 0; o < 4; ++o)
      for (int j = 0; j < 4; ++j) add(1, o == j ? 1.0f : 0.0f);  // head: identity
    add(4, 0.0f);
    len = tf::model::kHeaderBytes + p.size() + 4;
    h.u32(static_cast<uint32_t>(len));
    h.u32(0xC0FFEE01u);  // model id
    h.u32(40000);        // 40 Hz
    const uint8_t shape[] = {2, 2, 0, 1, 4, 0, 3, 1, 2, 0, 0, 0, 0, 0, 0, 0, 4, int8 ? uint8_t{1} : uint8_t{0}};
    for (uint8_t b : shape) h.u8(b);  // rows .. weight type
    std::memcpy(bytes + tf::model::kHeaderBytes, p.data(), p.size());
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

TEST_CASE("an int8 blob steps like its float twin within the quantization of its activations") {
  TinyBlob blob(true);
  tf::model::ModelView view;
  REQUIRE(tf::model::parse_blob(blob.bytes, blob.len, view) == BlobError::kOk);
  CHECK(view.shape.int8());
  CHECK(view.w.proj_w == nullptr);
  CHECK(view.w.proj_q == reinterpret_cast<const int8_t*>(blob.bytes + tf::model::kHeaderBytes + 4 * (8 + 10 + 20)));
  // the int8 rows read in place (the smallest arena), or widened to int16 at bind (room for it)
  const size_t compact = tf::model::arena_floats(view.shape), fast = tf::model::fast_arena_floats(view.shape);
  CHECK(fast > compact);
  std::vector<float> arena(fast);
  tf::model::TcnStepper in_place, widened;
  REQUIRE(in_place.bind(view, arena.data(), compact));
  CHECK_FALSE(in_place.widened());
  std::vector<float> arena2(fast);
  REQUIRE(widened.bind(view, arena2.data(), fast));
  CHECK(widened.widened());
  for (int t = 0; t < 12; ++t) {
    float counts[4], angles[4], angles_widened[4];
    for (int i = 0; i < 4; ++i) counts[i] = static_cast<float>(10 * t + i);
    in_place.step(counts, angles);
    widened.step(counts, angles_widened);
    for (int i = 0; i < 4; ++i) {
      CHECK(angles_widened[i] == angles[i]);  // the same integers either way
      const float want = counts[i] + (t >= 4 ? static_cast<float>(10 * (t - 4) + i) : 0.0f);
      CHECK(angles[i] == doctest::Approx(want).epsilon(2e-4));  // int16 activations: 1 part in 32767
    }
  }
}

TEST_CASE("an int8 blob with a layer of inputs not a multiple of four, or an unknown weight type, is refused") {
  tf::model::ModelView view;
  TinyBlob b(true);
  b.bytes[37] = 2;  // no weight type 2
  b.seal();
  CHECK(tf::model::parse_blob(b.bytes, b.len, view) == BlobError::kBadShape);
  tf::model::Shape s;
  s.rows = s.cols = 2;
  s.conv_channels = 1;
  s.tcn_channels = 6;  // 6 features: SMLAD rows go 4 weights a word
  s.kernel = 3;
  s.n_dilations = 1;
  s.dilations[0] = 1;
  s.outputs = 4;
  CHECK(tf::model::payload_bytes(s) > 0);
  s.weight_type = tf::model::WeightType::kInt8;
  CHECK(tf::model::payload_bytes(s) == 0);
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
