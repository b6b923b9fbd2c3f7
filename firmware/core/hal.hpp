// The whole contract between the core and a chip. Ports implement it; the core includes nothing else.
#pragma once
#include <cstddef>
#include <cstdint>

#include "wire.hpp"

namespace tf {

struct LinkInfo {
  wire::LinkKind kind;
  uint32_t bytes_per_s;  // what the link carries end to end (baud / 10 for 8N1 serial)
};

class Hal {
 public:
  virtual uint32_t micros() = 0;  // free-running, wraps at 2^32
  virtual void delay_us(uint32_t us) = 0;
  virtual void select_bank(uint8_t bank) = 0;  // wire::kNoBank switches every bank off
  virtual void set_oversampling(uint8_t n) = 0;
  virtual uint16_t read_input(uint8_t input) = 0;  // 12-bit counts
  virtual uint16_t read_rail() = 0;                // the ADC reading its own reference: 4095 when sound
  virtual size_t link_space() = 0;                 // bytes link_write takes now without blocking
  virtual void link_write(const uint8_t* data, size_t len) = 0;
  virtual LinkInfo link_info() = 0;
  virtual void set_scan_period_us(uint32_t period_us) = 0;  // 0 stops the scan timer
  virtual bool storage_read(uint8_t* data, size_t len) = 0;
  virtual bool storage_write(const uint8_t* data, size_t len) = 0;

 protected:
  ~Hal() = default;
};

}  // namespace tf
