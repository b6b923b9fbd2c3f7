// Link check for the Cortex-M7 toolchain: the core plus a Hal that touches nothing, so the image
// pulls in every core function a real port does. Built by `make firmware-check`, never flashed.
#include "../../core/device.hpp"

namespace {
class NullHal final : public tf::Hal {
 public:
  uint32_t micros() override { return t_ += 25; }
  void delay_us(uint32_t us) override { t_ += us; }
  void select_bank(uint8_t) override {}
  void set_oversampling(uint8_t) override {}
  uint16_t read_input(uint8_t input) override { return static_cast<uint16_t>(input * 100u); }
  uint16_t read_rail() override { return tf::wire::kAdcMax; }
  size_t link_space() override { return 512; }
  void link_write(const uint8_t* data, size_t len) override { sink_ ^= len ? data[0] : 0; }
  tf::LinkInfo link_info() override { return {tf::wire::LinkKind::kUsb, 1000000}; }
  void set_scan_period_us(uint32_t) override {}
  bool storage_read(uint8_t*, size_t) override { return false; }
  bool storage_write(const uint8_t*, size_t) override { return true; }
  volatile uint8_t sink_ = 0;

 private:
  uint32_t t_ = 0;
};

NullHal hal;
tf::Device band(tf::band_board(), hal, tf::kFirmwareVersion);
}  // namespace

int main() {
  band.begin();
  const uint8_t start[] = {0x03, 0x03, 0x28, 0x01, 0x04, 0xB0, 0x9A, 0x00};  // any bytes will do
  for (;;) {
    band.on_rx(start, sizeof(start));
    band.on_scan_ticks(1);
  }
}
