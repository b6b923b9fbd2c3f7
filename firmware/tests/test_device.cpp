#include <doctest/doctest.h>

#include "../core/device.hpp"
#include "device_rig.hpp"

using tf::wire::MsgType;

TEST_CASE("PING is acked with its token; GET_INFO describes the band") {
  Rig r;
  auto out = r.send({0x01, 0x78, 0x56, 0x34, 0x12});
  REQUIRE(out.size() == 1);
  CHECK(out[0][0] == 0x84);
  CHECK(u32_at(out[0], 2) == 0x12345678);
  out = r.send({0x02});
  REQUIRE(out.size() == 1);
  CHECK(out[0][0] == 0x82);
  CHECK(out[0][1] == tf::wire::kProtocolVersion);
  CHECK(out[0][5] == 1);  // band
}

TEST_CASE("START over Bluetooth is refused with the highest rate that fits") {
  Rig r;
  r.hal.link = {tf::wire::LinkKind::kBluetooth, 11520};
  auto out = r.send({0x03, 0xE8, 0x03, 4});  // 1000 Hz
  REQUIRE(out.size() == 1);
  CHECK(out[0][0] == 0x85);
  CHECK(out[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kRateExceedsLink));
  const uint32_t fits = u32_at(out[0], 3);
  CHECK(fits == 11520 * 90 / 100 / tf::msg::data_wire_size(28));
  CHECK(r.dev.streaming() == false);
  out = r.send({0x03, static_cast<uint8_t>(fits), 0, 4});
  CHECK(out[0][0] == 0x84);
  CHECK(r.hal.period_us == 1000000 / fits);
}

TEST_CASE("out of range commands get NAKs with codes and change nothing") {
  Rig r;
  CHECK(r.send({0x03, 0, 0, 4})[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kOutOfRange));
  CHECK(r.send({0x03, 40, 0, 3})[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kOutOfRange));
  CHECK(r.send({0x08, 0x11, 0x27})[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kOutOfRange));
  CHECK(r.send({0x03, 40})[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kBadLength));
  CHECK(r.send({0x55})[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kUnknownType));
  CHECK(r.dev.stats().rx_rejected == 5);
  CHECK(r.dev.settle_us() == tf::kBandSettleUsDefault);
}

TEST_CASE("streaming: sequence numbers, timestamps and raw values in board order") {
  Rig r;
  r.hal.adc[1][13] = 3000;
  r.send({0x03, 40, 0, 4});
  auto f = r.tick();
  REQUIRE(f.size() == 1);
  CHECK(f[0][0] == 0x81);
  CHECK(u32_at(f[0], 1) == 0);
  CHECK(f[0][14] == 28);
  CHECK(u16_at(f[0], 15 + 2 * 27) == 3000);
  f = r.tick();
  CHECK(u32_at(f[0], 1) == 1);
  CHECK(u32_at(f[0], 5) == 2 * 25000);
}

TEST_CASE("a host that stops reading costs whole frames, counted and flagged in the next one") {
  Rig r;
  r.send({0x03, 100, 0, 4});
  r.tick();
  r.hal.space = 10;  // link full
  for (int i = 0; i < 5; ++i) CHECK(r.tick().empty());
  r.hal.space = 1 << 20;
  auto f = r.tick();
  REQUIRE(f.size() == 1);
  CHECK(u32_at(f[0], 1) == 6);
  CHECK((f[0][9] & tf::wire::flags::kOverflow) != 0);
  CHECK(u16_at(f[0], 12) == 5);
  CHECK(r.dev.stats().frames_dropped == 5);
  CHECK((r.tick()[0][9] & tf::wire::flags::kOverflow) == 0);
}

TEST_CASE("missed timer slots are overruns that keep the time base") {
  Rig r;
  r.send({0x03, 40, 0, 4});
  r.tick();
  auto f = r.tick(3);  // loop fell two periods behind
  REQUIRE(f.size() == 1);
  CHECK(u32_at(f[0], 1) == 3);
  CHECK((f[0][9] & tf::wire::flags::kScanOverrun) != 0);
  CHECK(r.dev.stats().scan_overruns == 2);
}

TEST_CASE("a scan slower than its period is flagged as an overrun") {
  Rig r;
  r.send({0x08, 0x10, 0x27});  // 10 ms settle, two banks: 20 ms per scan
  r.send({0x03, 100, 0, 4});   // 10 ms period
  r.tick();
  auto f = r.tick();
  CHECK((f[0][9] & tf::wire::flags::kScanOverrun) != 0);
}

TEST_CASE("baseline: capture while stopped, id increments, stored, restored at boot") {
  Rig r;
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < 14; ++i) r.hal.adc[b][i] = 700;
  auto out = r.send({0x05, 10, 0, 20, 0});
  REQUIRE(out[0][0] == 0x84);
  CHECK(r.hal.period_us == 25000);  // scans run to capture
  std::vector<Payload> f;
  for (int i = 0; i < 10; ++i) f = r.tick();
  REQUIRE(f.size() == 1);
  CHECK(f[0][0] == 0x83);
  CHECK(u16_at(f[0], 1) == 1);  // id
  CHECK(f[0][5] == 1);          // valid
  CHECK(u16_at(f[0], 7) == 700);
  CHECK(r.hal.period_us == 0);  // not streaming: timer stops again

  FakeHal hal2;
  hal2.storage = r.hal.storage;
  tf::Device rebooted(tf::band_board(), hal2, {1, 0, 0});
  rebooted.begin();
  CHECK(rebooted.baseline().id == 1);
  CHECK(rebooted.baseline().valid == 1);
  CHECK(rebooted.baseline().mean[5] == 700);
}

TEST_CASE("baseline capture on a moving arm is refused with the channel and spread") {
  Rig r;
  r.send({0x03, 40, 0, 4});
  r.send({0x05, 4, 0, 20, 0});
  std::vector<Payload> f;
  for (int i = 0; i < 4; ++i) {
    r.hal.adc[0][3] = static_cast<uint16_t>(500 + 30 * i);
    f = r.tick();
  }
  REQUIRE(f.size() == 2);
  CHECK(f[0][0] == 0x81);
  CHECK((f[0][9] & tf::wire::flags::kCapturing) != 0);
  CHECK(f[1][0] == 0x85);
  CHECK(f[1][2] == static_cast<uint8_t>(tf::wire::NakCode::kBaselineMoved));
  CHECK(u32_at(f[1], 3) == (3u << 16 | 90u));
  CHECK(r.dev.baseline().valid == 0);
}

TEST_CASE("a second capture while one runs is busy; clear keeps the id growing") {
  Rig r;
  r.send({0x05, 2, 0, 20, 0});
  CHECK(r.send({0x05, 2, 0, 20, 0})[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kBusy));
  r.tick();
  r.tick();
  CHECK(r.dev.baseline().id == 1);
  CHECK(r.send({0x07})[0][0] == 0x84);
  CHECK(r.dev.baseline().valid == 0);
  CHECK(r.dev.baseline().id == 1);
}

TEST_CASE("storage failure is reported, not hidden") {
  Rig r;
  r.hal.storage_fails = true;
  r.send({0x05, 1, 0, 20, 0});
  auto f = r.tick();
  CHECK(f[0][2] == static_cast<uint8_t>(tf::wire::NakCode::kStorageFailed));
  CHECK(r.dev.baseline().valid == 0);
}

TEST_CASE("line garbage costs at most the frame it lands in") {
  Rig r;
  const uint8_t junk[] = {0x13, 0x37, 0x00, 0x99, 0x00};
  r.dev.on_rx(junk, sizeof(junk));
  auto out = r.hal.take_frames();
  CHECK(out.size() == 2);  // two NAKs
  CHECK(r.send({0x01, 1, 0, 0, 0})[0][0] == 0x84);
  CHECK(r.dev.stats().rx_framing_errors + r.dev.stats().rx_crc_errors == 2);
}

TEST_CASE("GET_STATS reports counters and RESET_STATS clears them") {
  Rig r;
  r.send({0x03, 40, 0, 4});
  r.tick();
  r.tick();
  auto s = r.send({0x09});
  REQUIRE(s[0][0] == 0x87);
  CHECK(u32_at(s[0], 1) == 2);  // scanned
  CHECK(u32_at(s[0], 5) == 2);  // sent
  r.send({0x0A});
  CHECK(r.dev.stats().frames_scanned == 0);
}

TEST_CASE("saturation is flagged") {
  Rig r;
  r.hal.adc[0][0] = 4095;
  r.send({0x03, 40, 0, 4});
  CHECK((r.tick()[0][9] & tf::wire::flags::kSaturated) != 0);
}

TEST_CASE("the glove is the same core with another board") {
  FakeHal hal;
  tf::Device glove(tf::glove_board(), hal, {1, 0, 0});
  glove.begin();
  hal.take_frames();
  const auto f = command_frame({0x03, 40, 0, 4});
  glove.on_rx(f.data(), f.size());
  hal.take_frames();
  hal.now += 25000;
  glove.on_scan_ticks(1);
  auto d = hal.take_frames();
  REQUIRE(d.size() == 1);
  CHECK(d[0][14] == 10);
  CHECK(d[0].size() == 15 + 20);
}

TEST_CASE("seq counts streamed slots only: STOP, a capture while stopped, START leave no gap") {
  Rig r;
  r.send({0x03, 100, 0, 4});  // START 100 Hz
  auto frames = r.tick();
  REQUIRE(frames.size() == 1);
  const uint32_t first = u32_at(frames[0], 1);
  r.send({0x04});                  // STOP
  r.send({0x05, 10, 0, 0xFF, 0});  // CAPTURE_BASELINE 10 frames, max spread 255, while stopped
  for (int i = 0; i < 12; ++i) r.tick();
  r.send({0x03, 100, 0, 4});
  std::vector<Payload> data;
  for (const auto& f : r.tick()) {
    if (f[0] == 0x81) data.push_back(f);
  }
  REQUIRE(data.size() == 1);
  CHECK(u32_at(data[0], 1) == first + 1);
}

// An 8 x 8 grid of direct inputs at 9 Hz: the largest board the core runs (a replayed recording's).
static tf::BoardConfig grid_8x8() {
  tf::BoardConfig b = tf::band_board();
  b.n_channels = 64;
  b.n_banks = 0;
  b.grid_rows = b.grid_cols = 8;
  for (uint8_t ch = 0; ch < 64; ++ch)
    b.sensors[ch] = {tf::wire::kNoBank, ch, static_cast<uint8_t>(ch / 8), static_cast<uint8_t>(ch % 8)};
  b.rate_min = b.rate_default = b.rate_max = 9;
  return b;
}

TEST_CASE("a 64-channel board streams, stores its baseline, says its shape and answers DIAG, each in one frame") {
  const tf::BoardConfig board = grid_8x8();
  FakeHal hal;
  for (uint8_t in = 0; in < 64; ++in) hal.adc[0][in] = static_cast<uint16_t>(1000 + in);
  tf::Device dev(board, hal, {1, 0, 0});
  dev.begin();
  hal.take_frames();
  auto send = [&](Payload cmd) {
    const auto f = command_frame(std::move(cmd));
    dev.on_rx(f.data(), f.size());
    return hal.take_frames();
  };
  auto info = send({0x02});
  REQUIRE(info.size() == 1);
  CHECK(info[0][0] == 0x82);
  CHECK(info[0][24] == 8);  // grid rows, cols, n
  CHECK(info[0][25] == 8);
  CHECK(info[0][26] == 64);
  CHECK(info[0].size() == tf::msg::kInfoMaxPayload - 2);
  CHECK(send({0x03, 10, 0, 4})[0][0] == 0x85);  // 10 Hz is outside the board's 9..9
  REQUIRE(send({0x03, 9, 0, 4})[0][0] == 0x84);
  CHECK(hal.period_us == 111111);
  hal.now += 111111;
  dev.on_scan_ticks(1);
  auto d = hal.take_frames();
  REQUIRE(d.size() == 1);
  CHECK(d[0][14] == 64);
  CHECK(u16_at(d[0], 15 + 2 * 63) == 1063);
  send({0x04});
  REQUIRE(send({0x05, 4, 0, 20, 0})[0][0] == 0x84);
  std::vector<Payload> f;
  for (uint32_t i = 1; i <= 4; ++i) {
    hal.now += 111111;
    dev.on_scan_ticks(1);
    f = hal.take_frames();
  }
  REQUIRE(f.size() == 1);
  CHECK(f[0][0] == 0x83);
  CHECK(f[0].size() == tf::msg::kBaselineMaxPayload - 2);
  CHECK(hal.storage.size() == tf::kBaselineImageSize);
  FakeHal hal2;
  hal2.storage = hal.storage;
  tf::Device rebooted(board, hal2, {1, 0, 0});
  rebooted.begin();
  CHECK(rebooted.baseline().valid == 1);
  CHECK(rebooted.baseline().mean[63] == 1063);
  auto diag = send({0x0F, 4});
  REQUIRE(diag.size() == 1);
  CHECK(diag[0][0] == 0x89);
  CHECK(diag[0][1] == 64);  // inputs
  CHECK(diag[0].size() == tf::wire::kMaxPayload - 2);
}
