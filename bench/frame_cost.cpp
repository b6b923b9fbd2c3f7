// Builds N DATA frames (pack, CRC, COBS) with the core; `make bench` runs it under callgrind twice
// (N and 0) and reports the instruction difference per frame.
#include <cstdio>
#include <cstdlib>

#include "../firmware/core/framer.hpp"
#include "../firmware/core/messages.hpp"

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 1000;
  tf::msg::Data d;
  d.n = 28;
  d.flags = 4;
  d.baseline_id = 3;
  for (int i = 0; i < 28; ++i) d.raw[i] = static_cast<uint16_t>(1000 + 37 * i);
  uint8_t out[tf::kMaxFrame];
  unsigned sink = 0;
  for (long i = 0; i < n; ++i) {
    d.seq = static_cast<uint32_t>(i);
    d.t_us = static_cast<uint32_t>(i * 25000);
    d.raw[i % 28] = static_cast<uint16_t>(i & 0xFFF);
    sink += static_cast<unsigned>(tf::build_frame(d, out, sizeof(out))) + out[3];
  }
  std::printf("%u\n", sink);
  return 0;
}
