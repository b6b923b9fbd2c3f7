// tf::Hal for the Cortex-M7 under QEMU mps2-an500: SysTick clock and scan timer, UART0 as the host
// link, UART1 as the sensor feed (the virtual forearm answers each bank selection with its 14 counts).
#pragma once
#include "../../core/hal.hpp"
#include "../../core/baseline.hpp"
#include "../../core/ram_storage.hpp"
#include "cmsdk_uart.hpp"

namespace tf::qemu {

constexpr uint32_t kCpuHz = 25000000;       // mps2-an500 SYSCLK
constexpr uint32_t kUartBytesPerS = 20000;  // what QEMU's one-byte UART carried when probed (13-25 kB/s)
constexpr uint8_t kFeedRequest = 0xB0;      // | bank: "send me this bank's 14 counts"
constexpr uint8_t kFeedAnswer = 0xA0;       // | bank: starts the answer, so a late one cannot shift the next
constexpr uint8_t kFeedNoBank = 0x0F;       // the bank code of "every bank off"

class QemuHal final : public Hal {
 public:
  QemuHal();
  void begin();
  uint32_t take_ticks();
  void on_systick();
  CmsdkUart& host() { return host_; }
  uint32_t feed_timeouts() const { return feed_timeouts_; }
  uint32_t feed_retries() const { return feed_retries_; }

  uint32_t micros() override;
  void delay_us(uint32_t us) override;
  void select_bank(uint8_t bank) override;
  void set_oversampling(uint8_t) override {}
  uint16_t read_input(uint8_t input) override;
  uint16_t read_rail() override { return wire::kAdcMax; }  // the feed models the inputs, not the ADC
  size_t link_space() override { return 1024; }            // writes wait for the one-byte TX register
  void link_write(const uint8_t* data, size_t len) override { host_.write(data, len); }
  LinkInfo link_info() override { return {wire::LinkKind::kUart, kUartBytesPerS}; }
  void set_scan_period_us(uint32_t period_us) override;
  bool storage_read(uint8_t* data, size_t len) override;
  bool storage_write(const uint8_t* data, size_t len) override;

 private:
  CmsdkUart host_{0x40004000};
  CmsdkUart feed_{0x40005000};
  volatile uint32_t ms_ = 0;
  volatile uint32_t ticks_ = 0;
  volatile uint32_t period_us_ = 0;
  volatile uint32_t acc_us_ = 0;
  uint16_t values_[14] = {};
  bool off_pending_ = false;  // every bank off, its counts not asked for yet: scans never read them
  bool request_bank(uint8_t bank);
  uint32_t feed_timeouts_ = 0;
  uint32_t feed_retries_ = 0;
  bool second_header_seen_ = false;
  bool feed_answered_ = false;
  RamStorage<kBaselineImageSize> storage_;
};

}  // namespace tf::qemu
