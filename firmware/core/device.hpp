// The firmware's brain, shared by every port: commands in, scans on timer ticks, frames out.
#pragma once
#include <cstddef>
#include <cstdint>

#include "baseline.hpp"
#include "board.hpp"
#include "cobs.hpp"
#include "hal.hpp"
#include "messages.hpp"
#include "model_slot.hpp"
#include "version.hpp"

namespace tf {

class Device {
 public:
  Device(const BoardConfig& board, Hal& hal, FirmwareVersion version);

  void begin();                                 // restore the stored baseline, stay stopped
  void on_rx(const uint8_t* data, size_t len);  // bytes from the active link, any chunking
  // Called from the loop once per timer period that has elapsed; ticks > 1 means the loop fell
  // behind: the missed slots are counted as overruns and keep their sequence numbers.
  void on_scan_ticks(uint32_t ticks);

  bool streaming() const { return streaming_; }
  uint16_t rate_hz() const { return rate_hz_; }
  uint16_t settle_us() const { return settle_us_; }
  const msg::Stats& stats() const { return stats_; }
  const msg::Baseline& baseline() const { return baseline_; }
  const uint16_t* last_raw() const { return raw_; }
  uint16_t max_rate_on_link() const;
  uint8_t output() const { return output_; }
  // The port attaches the model's memory (and any model compiled into flash) before begin().
  ModelSlot& model() { return model_; }
  const BoardConfig& board() const { return board_; }

 private:
  void handle(const msg::Command& c);
  void handle_start(const msg::Start& s);
  void handle_capture(const msg::CaptureBaseline& c);
  void finish_capture();
  void scan_and_send(uint32_t missed);
  bool send_data(uint32_t t0, bool was_capturing);
  void update_timer();
  template <class Message>
  bool send(const Message& m);
  void ack(wire::MsgType type, uint32_t value = 0);
  void nak(uint8_t type, wire::NakCode code, uint32_t detail = 0);
  void log(wire::LogLevel level, const char* text);
  void send_info();
  void handle_model(const msg::Command& c);
  void handle_diag(const msg::RunDiag& d);
  void reply(wire::MsgType type, const SlotResult& r);

  const BoardConfig& board_;
  Hal& hal_;
  FirmwareVersion version_;
  FrameSplitter splitter_;
  BaselineCapture capture_;
  msg::Baseline baseline_;
  msg::Stats stats_;
  uint16_t raw_[wire::kMaxChannels] = {};
  uint32_t seq_ = 0;
  uint16_t pending_dropped_ = 0;
  bool pending_overrun_ = false;
  bool streaming_ = false;
  uint16_t rate_hz_;
  uint16_t settle_us_;
  uint8_t oversampling_;
  uint8_t output_ = wire::output::kData;
  ModelSlot model_;
};

}  // namespace tf
