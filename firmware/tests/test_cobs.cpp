#include <doctest/doctest.h>

#include <cstring>
#include <random>
#include <vector>

#include "../core/cobs.hpp"
#include "../core/framer.hpp"

TEST_CASE("cobs round-trips random payloads of every length up to the maximum") {
  std::mt19937 rng(1);
  for (size_t len = 1; len <= tf::wire::kMaxPayload; ++len) {
    std::vector<uint8_t> src(len), enc(len + len / 254 + 2), dec(len);
    for (auto& b : src) b = static_cast<uint8_t>(rng() % 4 == 0 ? 0 : rng());
    const size_t n = tf::cobs_encode(src.data(), len, enc.data(), enc.size());
    REQUIRE(n > 0);
    CHECK(std::memchr(enc.data(), 0, n) == nullptr);
    CHECK(tf::cobs_decode(enc.data(), n, dec.data(), dec.size()) == static_cast<int>(len));
    CHECK(src == dec);
  }
}

TEST_CASE("cobs encode refuses a destination that is too small") {
  uint8_t src[10] = {}, dst[10];
  CHECK(tf::cobs_encode(src, 10, dst, 10) == 0);
}

TEST_CASE("cobs handles a 254-byte run with no zero") {
  std::vector<uint8_t> src(254, 7), enc(300), dec(254);
  const size_t n = tf::cobs_encode(src.data(), src.size(), enc.data(), enc.size());
  CHECK(enc[0] == 0xFF);
  CHECK(tf::cobs_decode(enc.data(), n, dec.data(), dec.size()) == 254);
  CHECK(src == dec);
}

TEST_CASE("splitter recovers at the next delimiter after garbage of any length") {
  tf::FrameSplitter s;
  for (int i = 0; i < 1000; ++i) CHECK(s.push(static_cast<uint8_t>(1 + i % 200)) == tf::FrameStatus::kNone);
  CHECK(s.push(0) == tf::FrameStatus::kTooLong);
  uint8_t payload[8] = {0x02};
  uint8_t frame[16];
  const size_t n = tf::frame_payload(payload, 1, frame, sizeof(frame));
  tf::FrameStatus last = tf::FrameStatus::kNone;
  for (size_t i = 0; i < n; ++i) last = s.push(frame[i]);
  CHECK(last == tf::FrameStatus::kFrame);
  CHECK(s.payload_len() == 1);
  CHECK(s.payload()[0] == 0x02);
}
