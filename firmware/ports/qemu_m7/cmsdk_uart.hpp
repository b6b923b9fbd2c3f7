// CMSDK APB UART of mps2-an500 (UART0 0x40004000 host link, UART1 0x40005000 sensor feed).
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace tf::qemu {

class CmsdkUart {
 public:
  explicit CmsdkUart(uintptr_t base) : base_(base) {}
  void begin() {
    reg(0x10) = 16;  // BAUDDIV: the minimum; QEMU ignores the rate
    reg(0x08) = 3;   // CTRL: TX and RX enabled
  }
  bool rx_ready() const { return (reg(0x04) & 2u) != 0; }
  bool tx_full() const { return (reg(0x04) & 1u) != 0; }
  uint8_t read() const { return static_cast<uint8_t>(reg(0x00)); }
  void write(uint8_t b) {
    while (tx_full()) {
    }
    reg(0x00) = b;
  }
  void write(const uint8_t* d, size_t n) {
    for (size_t i = 0; i < n; ++i) write(d[i]);
  }

 private:
  volatile uint32_t& reg(uintptr_t off) const { return *reinterpret_cast<volatile uint32_t*>(base_ + off); }
  uintptr_t base_;
};

}  // namespace tf::qemu
