#include "teensy_hal.hpp"

#include <avr/eeprom.h>

#include "pins.hpp"

namespace tf::teensy {
namespace {
volatile uint32_t g_ticks = 0;
uint8_t g_serial1_tx_extra[kSerial1ExtraTxBytes];
void on_timer() { g_ticks = g_ticks + 1; }
}  // namespace

void TeensyHal::begin() {
  Serial.begin(115200);  // USB CDC: the baud rate is ignored
  Serial1.begin(kBluetoothBaud);
  Serial1.addMemoryForWrite(g_serial1_tx_extra, sizeof(g_serial1_tx_extra));
  analogReadResolution(12);
  for (uint8_t pin : kBankGate) {
    pinMode(pin, OUTPUT);
    digitalWriteFast(pin, LOW);
  }
}

void TeensyHal::poll_links(void (*on_rx)(const uint8_t*, size_t, void*), void* ctx) {
  uint8_t buf[64];
  while (int n = Serial.available()) {
    const size_t got = Serial.readBytes(reinterpret_cast<char*>(buf), n < 64 ? n : 64);
    bluetooth_active_ = false;
    on_rx(buf, got, ctx);
  }
  while (int n = Serial1.available()) {
    const size_t got = Serial1.readBytes(reinterpret_cast<char*>(buf), n < 64 ? n : 64);
    bluetooth_active_ = true;
    on_rx(buf, got, ctx);
  }
}

uint32_t TeensyHal::take_ticks() {
  noInterrupts();
  const uint32_t n = g_ticks;
  g_ticks = 0;
  interrupts();
  return n;
}

void TeensyHal::select_bank(uint8_t bank) {
  for (uint8_t b = 0; b < 2; ++b) digitalWriteFast(kBankGate[b], b == bank ? HIGH : LOW);
}

uint16_t TeensyHal::read_input(uint8_t input) {
  const uint8_t pin = board_.kind == wire::DeviceKind::kGlove ? kGloveInputs[input] : kBandInputs[input];
  return static_cast<uint16_t>(analogRead(pin));
}

uint16_t TeensyHal::read_rail() {
  // ADC1 input 25 is VREFSH, the converter's own high reference (i.MX RT1060 reference manual,
  // ADC_HC ADCH), for self-test: a sound ADC reads full scale.
  ADC1_HC0 = 25;
  while (!(ADC1_HS & ADC_HS_COCO0)) {
  }
  return static_cast<uint16_t>(ADC1_R0);
}

size_t TeensyHal::link_space() {
  return static_cast<size_t>(bluetooth_active_ ? Serial1.availableForWrite() : Serial.availableForWrite());
}

void TeensyHal::link_write(const uint8_t* data, size_t len) {
  if (bluetooth_active_) {
    Serial1.write(data, len);
  } else {
    Serial.write(data, len);
  }
}

LinkInfo TeensyHal::link_info() {
  if (bluetooth_active_) return {wire::LinkKind::kBluetooth, kBluetoothBaud / 10};
  return {wire::LinkKind::kUsb, kUsbBytesPerS};
}

void TeensyHal::set_scan_period_us(uint32_t period_us) {
  timer_.end();
  noInterrupts();
  g_ticks = 0;
  interrupts();
  if (period_us != 0) timer_.begin(on_timer, period_us);
}

// The core's EEPROM emulation (eeprom.c, in flash): block reads and writes at a byte address.
bool TeensyHal::storage_read(uint8_t* data, size_t len) {
  eeprom_read_block(data, reinterpret_cast<const void*>(kEepromBaselineAddr), len);
  return true;
}

bool TeensyHal::storage_write(const uint8_t* data, size_t len) {
  eeprom_write_block(data, reinterpret_cast<void*>(kEepromBaselineAddr), len);  // skips bytes that match
  uint8_t check[64];
  for (size_t done = 0; done < len; done += sizeof(check)) {  // read back: a worn cell shows here
    const size_t n = len - done < sizeof(check) ? len - done : sizeof(check);
    eeprom_read_block(check, reinterpret_cast<const void*>(kEepromBaselineAddr + done), n);
    if (memcmp(check, data + done, n) != 0) return false;
  }
  return true;
}

}  // namespace tf::teensy
