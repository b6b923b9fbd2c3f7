// libFuzzer target: arbitrary bytes into the frame splitter, the command decoder and a whole Device
// (commands, scans, replies). Any crash, sanitizer report or stuck state is a finding.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../core/cobs.hpp"
#include "../core/device.hpp"
#include "../core/messages.hpp"

namespace {
class FuzzHal final : public tf::Hal {
 public:
  uint32_t micros() override { return now_; }
  void delay_us(uint32_t us) override { now_ += us; }
  void select_bank(uint8_t) override {}
  void set_oversampling(uint8_t) override {}
  uint16_t read_input(uint8_t input) override { return static_cast<uint16_t>((input * 97u + now_) & 0xFFF); }
  uint16_t read_rail() override { return tf::wire::kAdcMax; }
  size_t link_space() override { return space_; }
  void link_write(const uint8_t*, size_t len) override { space_ = len > space_ ? 0 : space_ - len; }
  tf::LinkInfo link_info() override { return {tf::wire::LinkKind::kBluetooth, 11520}; }
  void set_scan_period_us(uint32_t p) override { period_ = p; }
  bool storage_read(uint8_t* d, size_t n) override {
    std::memcpy(d, store_, n < sizeof(store_) ? n : sizeof(store_));
    return true;
  }
  bool storage_write(const uint8_t* d, size_t n) override {
    std::memcpy(store_, d, n < sizeof(store_) ? n : sizeof(store_));
    return true;
  }
  uint32_t now_ = 0, period_ = 0;
  size_t space_ = 4096;
  uint8_t store_[256] = {};
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tf::FrameSplitter splitter;
  for (size_t i = 0; i < size; ++i) {
    if (splitter.push(data[i]) == tf::FrameStatus::kFrame) {
      tf::msg::Command c;
      (void)tf::msg::decode_command(splitter.payload(), splitter.payload_len(), c);
    }
  }
  FuzzHal hal;
  tf::Device dev(size && (data[0] & 1) ? tf::glove_board() : tf::band_board(), hal, {1, 0, 0});
  dev.begin();
  // Interleave bytes with timer ticks and a link that fills and drains.
  for (size_t i = 0; i < size; i += 7) {
    dev.on_rx(data + i, size - i < 7 ? size - i : 7);
    hal.now_ += hal.period_ ? hal.period_ : 1000;
    dev.on_scan_ticks(1 + (data[i] & 3));
    hal.space_ = (data[i] & 0x80) ? 16 : 4096;
  }
  return 0;
}
