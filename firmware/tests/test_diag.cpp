#include <doctest/doctest.h>

#include "../core/device.hpp"
#include "../core/diag.hpp"
#include "device_rig.hpp"

using tf::wire::MsgType;
// DIAG body offsets: header 13 bytes, off[inputs], level[n], lo[n], hi[n], settle[inputs].
constexpr size_t kHeader = 1 + 13;

TEST_CASE("DIAG reads every input with the banks off, every channel with its bank alone, in one reply") {
  Rig r{true};
  for (uint8_t in = 0; in < 14; ++in) {
    r.hal.adc[0][in] = static_cast<uint16_t>(100 + in);
    r.hal.adc[1][in] = static_cast<uint16_t>(2000 + in);
    r.hal.adc_off[in] = in == 5 ? 777 : 0;  // input 5 leaks: a bank stuck on, or a floating input
  }
  r.hal.rail = 4090;
  const auto frames = r.send({static_cast<uint8_t>(MsgType::kRunDiag), 16});
  REQUIRE(frames.size() == 1);
  const Payload& p = frames[0];
  REQUIRE(p[0] == static_cast<uint8_t>(MsgType::kDiag));
  CHECK(p[1] == 14);  // inputs
  CHECK(p[2] == 28);  // channels
  CHECK(p[3] == 16);  // reads
  CHECK(u16_at(p, 4) == 4090);
  CHECK(p.size() == kHeader + 2 * 14 + 6 * 28 + 2 * 14);
  CHECK(u16_at(p, kHeader + 2 * 5) == 777);
  CHECK(u16_at(p, kHeader + 2 * 6) == 0);
  const size_t levels = kHeader + 2 * 14;
  // channel 9 = row 1, col 2: bank 0, input 9; channel 16 = row 2, col 2: bank 1, input 2
  CHECK(u16_at(p, levels + 2 * 9) == 109);
  CHECK(u16_at(p, levels + 2 * 16) == 2002);
  CHECK(u16_at(p, levels + 2 * 28 + 2 * 16) == 2002);  // lo == hi: a steady input
  CHECK(u16_at(p, levels + 4 * 28 + 2 * 16) == 2002);
  // never two banks on at once, and every bank off at the end
  bool both = false;
  for (size_t i = 1; i < r.hal.events.size(); ++i) {
    if (r.hal.events[i].rfind("bank:", 0) == 0 && r.hal.events[i] != "bank:255" &&
        r.hal.events[i - 1].rfind("bank:", 0) == 0 && r.hal.events[i - 1] != "bank:255")
      both = true;
  }
  CHECK_FALSE(both);
  CHECK(r.hal.bank == tf::wire::kNoBank);
  CHECK(r.hal.oversampling == 4);  // the streaming setting is back
}

TEST_CASE("DIAG's bits: a bit that no sample sets, or every sample sets, shows in the AND and OR") {
  Rig r{true};
  for (uint8_t in = 0; in < 14; ++in) {
    r.hal.adc[0][in] = static_cast<uint16_t>((300 + 37 * in) | 0x400);  // bit 10 stuck high
    r.hal.adc[1][in] = static_cast<uint16_t>((900 + 53 * in) | 0x400);
  }
  const auto frames = r.send({static_cast<uint8_t>(MsgType::kRunDiag), 0});  // 0: the default reads
  REQUIRE(frames.size() == 1);
  CHECK(frames[0][3] == tf::kDiagReadsDefault);
  CHECK((u16_at(frames[0], 6) & 0x400) != 0);  // AND
  CHECK((u16_at(frames[0], 8) & 0x800) == 0);  // OR: nothing reads that high
}

TEST_CASE("DIAG is refused while streaming and for an out-of-range read count") {
  Rig r{true};
  auto f = r.send({static_cast<uint8_t>(MsgType::kRunDiag), 65});
  REQUIRE(f.size() == 1);
  CHECK(f[0][0] == static_cast<uint8_t>(MsgType::kNak));
  CHECK(f[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kOutOfRange));
  r.send({static_cast<uint8_t>(MsgType::kStart), 40, 0, 0});
  f = r.send({static_cast<uint8_t>(MsgType::kRunDiag), 16});
  REQUIRE(f.size() == 1);
  CHECK(f[0][0] == static_cast<uint8_t>(MsgType::kNak));
  CHECK(f[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kBusy));
}
