// The Teensy 4.1 backend of tf::Hal: the only place (with main.cpp) that includes Arduino.h.
#pragma once
#include <Arduino.h>

#include "../../core/board.hpp"
#include "../../core/hal.hpp"

namespace tf::teensy {

class TeensyHal final : public Hal {
 public:
  explicit TeensyHal(const BoardConfig& board) : board_(board) {}
  void begin();
  void poll_links(void (*on_rx)(const uint8_t*, size_t, void*), void* ctx);
  uint32_t take_ticks();  // timer ticks since the last call (the ISR counts them)

  uint32_t micros() override { return ::micros(); }
  void delay_us(uint32_t us) override { delayMicroseconds(us); }
  void select_bank(uint8_t bank) override;
  void set_oversampling(uint8_t n) override { analogReadAveraging(n); }
  uint16_t read_input(uint8_t input) override;
  uint16_t read_rail() override;
  size_t link_space() override;
  void link_write(const uint8_t* data, size_t len) override;
  LinkInfo link_info() override;
  void set_scan_period_us(uint32_t period_us) override;
  bool storage_read(uint8_t* data, size_t len) override;
  bool storage_write(const uint8_t* data, size_t len) override;

 private:
  const BoardConfig& board_;
  bool bluetooth_active_ = false;  // the link that last delivered a byte answers
  IntervalTimer timer_;
};

}  // namespace tf::teensy
