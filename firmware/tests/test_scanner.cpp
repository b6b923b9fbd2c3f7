#include <doctest/doctest.h>

#include "../core/scanner.hpp"
#include "fake_hal.hpp"

TEST_CASE("band scan: break before make, settle, then 14 reads per bank in board order") {
  FakeHal hal;
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < 14; ++i) hal.adc[b][i] = static_cast<uint16_t>(1000 * b + i);
  uint16_t out[28];
  tf::scan_board(hal, tf::band_board(), 100, out);
  REQUIRE(hal.events.size() == 2 * (3 + 14) + 1);
  CHECK(hal.events[0] == "bank:255");
  CHECK(hal.events[1] == "bank:0");
  CHECK(hal.events[2] == "delay:100");
  CHECK(hal.events[3] == "read:0@0");
  CHECK(hal.events[17] == "bank:255");
  CHECK(hal.events[18] == "bank:1");
  CHECK(hal.events.back() == "bank:255");
  for (int ch = 0; ch < 28; ++ch) {
    const int row = ch / 7, col = ch % 7;
    CHECK(out[ch] == 1000 * (row / 2) + (row % 2) * 7 + col);
  }
}

TEST_CASE("glove scan: no bank switching, one read per channel") {
  FakeHal hal;
  for (int i = 0; i < 10; ++i) hal.adc[0][i] = static_cast<uint16_t>(50 + i);
  uint16_t out[10];
  tf::scan_board(hal, tf::glove_board(), 0, out);
  CHECK(hal.events.size() == 10);
  for (int i = 0; i < 10; ++i) CHECK(out[i] == 50 + i);
}

TEST_CASE("band map: each analog input is shared by exactly one sensor per bank") {
  const auto& b = tf::band_board();
  int uses[2][14] = {};
  for (int ch = 0; ch < 28; ++ch) ++uses[b.sensors[ch].bank][b.sensors[ch].input];
  for (auto& bank : uses)
    for (int u : bank) CHECK(u == 1);
}
