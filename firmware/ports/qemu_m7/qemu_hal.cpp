#include "qemu_hal.hpp"

#include <string.h>

namespace tf::qemu {
namespace {
volatile uint32_t& reg(uintptr_t a) { return *reinterpret_cast<volatile uint32_t*>(a); }
constexpr uintptr_t kSysTickCtrl = 0xE000E010, kSysTickLoad = 0xE000E014, kSysTickVal = 0xE000E018;
constexpr uintptr_t kIcsr = 0xE000ED04;
constexpr uint32_t kPendStSet = 1u << 26;
constexpr uint32_t kTicksPerMs = kCpuHz / 1000;
}  // namespace

QemuHal::QemuHal() = default;

void QemuHal::begin() {
  host_.begin();
  feed_.begin();
  reg(kSysTickLoad) = kTicksPerMs - 1;
  reg(kSysTickVal) = 0;
  reg(kSysTickCtrl) = 7;  // processor clock, interrupt, enable
}

void QemuHal::on_systick() {
  ms_ = ms_ + 1;
  const uint32_t period = period_us_;
  if (period == 0) return;
  uint32_t acc = acc_us_ + 1000;
  while (acc >= period) {
    acc -= period;
    ticks_ = ticks_ + 1;
  }
  acc_us_ = acc;
}

uint32_t QemuHal::take_ticks() {
  __asm volatile("cpsid i");
  const uint32_t n = ticks_;
  ticks_ = 0;
  __asm volatile("cpsie i");
  return n;
}

uint32_t QemuHal::micros() {
  // A wrap of the SysTick counter whose interrupt has not run yet (PENDSTSET) would otherwise
  // read as time going back by a millisecond.
  uint32_t ms, val;
  bool wrapped;
  do {
    ms = ms_;
    val = reg(kSysTickVal);
    wrapped = (reg(kIcsr) & kPendStSet) != 0;
    if (wrapped) val = reg(kSysTickVal);  // read after the wrap: belongs to ms + 1
  } while (ms != ms_);
  if (wrapped) ms += 1;
  return ms * 1000u + (kTicksPerMs - 1 - val) / (kTicksPerMs / 1000);
}

void QemuHal::delay_us(uint32_t us) {
  const uint32_t start = micros();
  while (micros() - start < us) {
  }
}

bool QemuHal::request_bank(uint8_t bank) {
  while (feed_.rx_ready()) feed_.read();  // stale bytes of an answer that came too late
  feed_.write(static_cast<uint8_t>(kFeedRequest | bank));
  // Answer: kFeedAnswer | bank twice (QEMU's one-byte RX register was seen to lose a byte right
  // after a request), then 14 u16 LE counts by analog input.
  uint8_t buf[28];
  size_t got = 0;
  bool synced = false;
  const uint32_t start = micros();
  // QEMU delays the first byte it delivers after boot by about a second; later answers take ms.
  const uint32_t timeout_us = feed_answered_ ? 250000u : 10000000u;
  while (got < sizeof(buf) && micros() - start < timeout_us) {
    if (!feed_.rx_ready()) continue;
    const uint8_t b = feed_.read();
    if (!synced) {
      synced = b == static_cast<uint8_t>(kFeedAnswer | bank);
      continue;
    }
    if (got == 0 && b == static_cast<uint8_t>(kFeedAnswer | bank) && !second_header_seen_) {
      second_header_seen_ = true;  // the repeated header
      continue;
    }
    buf[got++] = b;
  }
  second_header_seen_ = false;
  if (got < sizeof(buf)) return false;
  feed_answered_ = true;
  for (int i = 0; i < 14; ++i) values_[i] = static_cast<uint16_t>(buf[2 * i] | (buf[2 * i + 1] << 8));
  return true;
}

uint16_t QemuHal::read_input(uint8_t input) {
  if (off_pending_) {  // only DIAG reads with every bank off: ask the feed then, not at every scan
    off_pending_ = false;
    select_bank(kFeedNoBank);
  }
  return input < 14 ? values_[input] : 0;
}

void QemuHal::select_bank(uint8_t bank) {
  off_pending_ = bank == wire::kNoBank;
  if (off_pending_) return;
  for (int attempt = 0; attempt < 5; ++attempt) {
    if (request_bank(bank)) return;
    ++feed_retries_;
  }
  ++feed_timeouts_;
  memset(values_, 0, sizeof(values_));
}

void QemuHal::set_scan_period_us(uint32_t period_us) {
  acc_us_ = 0;
  ticks_ = 0;
  period_us_ = period_us;
}

bool QemuHal::storage_read(uint8_t* data, size_t len) { return storage_.read(data, len); }

bool QemuHal::storage_write(const uint8_t* data, size_t len) { return storage_.write(data, len); }

}  // namespace tf::qemu
