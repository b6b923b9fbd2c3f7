// A scriptable Hal for unit tests: records bank switching and link bytes, serves set ADC values.
#pragma once
#include <cstring>
#include <string>
#include <vector>

#include "../core/cobs.hpp"
#include "../core/framer.hpp"
#include "../core/hal.hpp"
#include "../core/messages.hpp"

struct FakeHal final : tf::Hal {
  uint32_t now = 0;
  uint8_t bank = tf::wire::kNoBank;
  std::vector<std::string> events;               // "bank:N", "delay:N", "read:input@bank"
  uint16_t adc[2][tf::wire::kMaxChannels] = {};  // [bank][input]; bank index 0 also serves a bankless board
  bool banked = false;                           // true: reads with every bank off give adc_off (else adc[0])
  uint16_t adc_off[tf::wire::kMaxChannels] = {};
  uint16_t rail = 4095;
  size_t space = 1 << 20;
  std::vector<uint8_t> tx;
  tf::LinkInfo link{tf::wire::LinkKind::kUsb, 1000000};
  uint32_t period_us = 0;
  std::vector<uint8_t> storage;
  bool storage_fails = false;
  uint8_t oversampling = 0;

  uint32_t micros() override { return now; }
  void delay_us(uint32_t us) override {
    now += us;
    events.push_back("delay:" + std::to_string(us));
  }
  void select_bank(uint8_t b) override {
    bank = b;
    events.push_back("bank:" + std::to_string(b));
  }
  void set_oversampling(uint8_t n) override { oversampling = n; }
  uint16_t read_input(uint8_t input) override {
    events.push_back("read:" + std::to_string(input) + "@" + std::to_string(bank));
    now += 2;
    if (bank == tf::wire::kNoBank && banked) return adc_off[input];
    return adc[bank == tf::wire::kNoBank ? 0 : bank][input];
  }
  uint16_t read_rail() override { return rail; }
  size_t link_space() override { return space; }
  void link_write(const uint8_t* d, size_t n) override {
    tx.insert(tx.end(), d, d + n);
    space -= n;
  }
  tf::LinkInfo link_info() override { return link; }
  void set_scan_period_us(uint32_t p) override { period_us = p; }
  bool storage_read(uint8_t* d, size_t n) override {
    if (storage.size() < n) return false;
    std::memcpy(d, storage.data(), n);
    return true;
  }
  bool storage_write(const uint8_t* d, size_t n) override {
    if (storage_fails) return false;
    storage.assign(d, d + n);
    return true;
  }

  // Decodes everything sent so far into payloads (type | body) and clears tx.
  std::vector<std::vector<uint8_t>> take_frames() {
    std::vector<std::vector<uint8_t>> out;
    tf::FrameSplitter s;
    for (uint8_t b : tx) {
      if (s.push(b) == tf::FrameStatus::kFrame) out.emplace_back(s.payload(), s.payload() + s.payload_len());
    }
    tx.clear();
    return out;
  }
};

inline std::vector<uint8_t> from_hex(const char* hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; hex[i] && hex[i + 1]; i += 2) {
    out.push_back(static_cast<uint8_t>(std::stoi(std::string(hex + i, 2), nullptr, 16)));
  }
  return out;
}

// Frames a host command the way a host would.
inline std::vector<uint8_t> command_frame(std::vector<uint8_t> payload) {
  uint8_t buf[tf::wire::kMaxPayload];
  std::memcpy(buf, payload.data(), payload.size());
  uint8_t out[300];
  const size_t n = tf::frame_payload(buf, payload.size(), out, sizeof(out));
  return std::vector<uint8_t>(out, out + n);
}
