#include <doctest/doctest.h>

#include <initializer_list>

#include "../core/baseline.hpp"
#include "../core/bytes.hpp"
#include "../core/crc16.hpp"

TEST_CASE("baseline capture: mean is rounded, spread is peak to peak") {
  tf::BaselineCapture cap;
  cap.begin(4, 10, 2);
  const uint16_t frames[4][2] = {{100, 7}, {101, 7}, {102, 8}, {104, 9}};
  for (int i = 0; i < 3; ++i) CHECK_FALSE(cap.add(frames[i]));
  CHECK(cap.add(frames[3]));
  uint8_t ch;
  uint16_t spread;
  CHECK(cap.accepted(ch, spread));
  tf::msg::Baseline b;
  cap.result(b);
  CHECK(b.mean[0] == 102);  // 407 / 4 = 101.75
  CHECK(b.mean[1] == 8);    // 31 / 4 = 7.75
  CHECK(b.spread[0] == 4);
  CHECK(b.frames == 4);
}

TEST_CASE("baseline capture refuses a moving arm and names the worst channel") {
  tf::BaselineCapture cap;
  cap.begin(2, 10, 3);
  const uint16_t a[3] = {100, 100, 100}, b[3] = {105, 100, 160};
  cap.add(a);
  cap.add(b);
  uint8_t ch;
  uint16_t spread;
  CHECK_FALSE(cap.accepted(ch, spread));
  CHECK(ch == 2);
  CHECK(spread == 60);
}

TEST_CASE("baseline image round-trips and any corruption is rejected") {
  tf::msg::Baseline b;
  b.id = 9;
  b.frames = 100;
  b.valid = 1;
  b.n = 28;
  for (int i = 0; i < 28; ++i) {
    b.mean[i] = static_cast<uint16_t>(500 + i);
    b.spread[i] = static_cast<uint16_t>(i);
  }
  uint8_t image[tf::kBaselineImageSize];
  const size_t len = tf::pack_baseline(b, image);
  CHECK(len == tf::baseline_image_size(28));
  tf::msg::Baseline out;
  REQUIRE(tf::unpack_baseline(image, len, 28, out));
  CHECK(out.id == 9);
  CHECK(out.mean[27] == 527);
  CHECK_FALSE(tf::unpack_baseline(image, len, 10, out));      // stored for another board
  CHECK_FALSE(tf::unpack_baseline(image, len - 1, 28, out));  // cut short
  for (size_t i = 0; i < len; i += 7) {
    image[i] ^= 0x20;
    CHECK_FALSE(tf::unpack_baseline(image, len, 28, out));
    image[i] ^= 0x20;
  }
}

TEST_CASE("a 64-channel baseline fills the largest image") {
  tf::msg::Baseline b;
  b.id = 3;
  b.valid = 1;
  b.n = 64;
  for (int i = 0; i < 64; ++i) b.mean[i] = static_cast<uint16_t>(4000 - i);
  uint8_t image[tf::kBaselineImageSize];
  CHECK(tf::pack_baseline(b, image) == sizeof(image));
  tf::msg::Baseline out;
  REQUIRE(tf::unpack_baseline(image, sizeof(image), 64, out));
  CHECK(out.mean[63] == 3937);
}

// An image as firmware before image v2 stored it: version 1, always 28 slots (a glove's padded with 0).
static size_t v1_image(const tf::msg::Baseline& b, uint8_t* out) {
  tf::ByteWriter w(out, tf::kBaselineV1ImageSize);
  w.u32(0x4C534254);
  w.u8(1);
  w.u16(b.id);
  w.u16(b.frames);
  w.u8(b.valid);
  w.u8(b.n);
  for (size_t i = 0; i < 28; ++i) w.u16(i < b.n ? b.mean[i] : 0);
  for (size_t i = 0; i < 28; ++i) w.u16(i < b.n ? b.spread[i] : 0);
  w.u16(tf::crc16_ccitt_false(out, w.size()));
  return w.size();
}

TEST_CASE("a baseline stored by the firmware before image v2 is still read, band or glove") {
  for (uint8_t n : {uint8_t{28}, uint8_t{10}}) {
    tf::msg::Baseline b;
    b.id = 5;
    b.valid = 1;
    b.n = n;
    for (int i = 0; i < n; ++i) b.mean[i] = static_cast<uint16_t>(700 + i);
    uint8_t image[tf::kBaselineV1ImageSize];
    const size_t len = v1_image(b, image);
    tf::msg::Baseline out;
    REQUIRE(tf::unpack_baseline(image, len, n, out));
    CHECK(out.mean[n - 1] == 700 + n - 1);
    if (n == 10) CHECK_FALSE(tf::unpack_baseline(image, tf::baseline_image_size(n), n, out));  // v2's length: short
  }
}
