#include <doctest/doctest.h>

#include "../core/crc16.hpp"

TEST_CASE("crc16 CCITT-FALSE check value of 123456789 is 0x29B1") {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(tf::crc16_ccitt_false(check, sizeof(check)) == 0x29B1);
}

TEST_CASE("crc16 of nothing is the init value and chunking does not matter") {
  CHECK(tf::crc16_ccitt_false(nullptr, 0) == 0xFFFF);
  const uint8_t data[] = {1, 2, 3, 4, 5, 6};
  const uint16_t whole = tf::crc16_ccitt_false(data, 6);
  CHECK(tf::crc16_ccitt_false(data + 2, 4, tf::crc16_ccitt_false(data, 2)) == whole);
}
