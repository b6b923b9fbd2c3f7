#include "device.hpp"

#include "diag.hpp"
#include "framer.hpp"
#include "scanner.hpp"

namespace tf {

using wire::MsgType;
using wire::NakCode;

Device::Device(const BoardConfig& board, Hal& hal, FirmwareVersion version)
    : board_(board),
      hal_(hal),
      version_(version),
      rate_hz_(board.rate_default),
      settle_us_(board.settle_us_default),
      oversampling_(board.oversampling_default) {
  baseline_.n = board.n_channels;
}

void Device::begin() {
  hal_.set_oversampling(oversampling_);
  hal_.select_bank(wire::kNoBank);
  uint8_t image[kBaselineImageSize];
  msg::Baseline restored;
  // this board's image, else one that firmware before image v2 stored (28 slots)
  const size_t sizes[] = {baseline_image_size(board_.n_channels), kBaselineV1ImageSize};
  for (size_t len : sizes) {
    if (len <= sizeof(image) && hal_.storage_read(image, len) &&
        unpack_baseline(image, len, board_.n_channels, restored)) {
      baseline_ = restored;
      log(wire::LogLevel::kInfo, "baseline restored from storage");
      return;
    }
  }
  log(wire::LogLevel::kInfo, "no stored baseline");
}

uint16_t Device::max_rate_on_link() const {
  const uint64_t budget = static_cast<uint64_t>(hal_.link_info().bytes_per_s) * wire::kLinkBudgetPercent / 100;
  const size_t per_frame = ((output_ & wire::output::kData) ? msg::data_wire_size(board_.n_channels) : 0) +
                           ((output_ & wire::output::kAngles) ? msg::angles_wire_size(model_.outputs()) : 0);
  const uint64_t fits = budget / per_frame;
  return static_cast<uint16_t>(fits < board_.rate_max ? fits : board_.rate_max);
}

void Device::on_rx(const uint8_t* data, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    const FrameStatus status = splitter_.push(data[i]);
    if (status == FrameStatus::kNone) continue;
    if (status == FrameStatus::kFrame) {
      ++stats_.rx_frames;
      msg::Command cmd;
      const auto err = msg::decode_command(splitter_.payload(), splitter_.payload_len(), cmd);
      const uint8_t type = splitter_.payload()[0];
      if (err == msg::DecodeError::kOk) {
        handle(cmd);
      } else {
        ++stats_.rx_rejected;
        nak(type, err == msg::DecodeError::kUnknownType ? NakCode::kUnknownType : NakCode::kBadLength);
      }
    } else if (status == FrameStatus::kBadCrc) {
      ++stats_.rx_crc_errors;
      nak(0, NakCode::kBadCrc);
    } else {
      ++stats_.rx_framing_errors;
      nak(0, status == FrameStatus::kTooLong ? NakCode::kFrameTooLong : NakCode::kBadFraming);
    }
  }
}

void Device::handle(const msg::Command& c) {
  switch (c.type) {
    case MsgType::kPing:
      ack(c.type, c.ping.token);
      break;
    case MsgType::kGetInfo:
      send_info();
      break;
    case MsgType::kStart:
      handle_start(c.start);
      break;
    case MsgType::kStop:
      streaming_ = false;
      update_timer();
      ack(c.type);
      break;
    case MsgType::kCaptureBaseline:
      handle_capture(c.capture_baseline);
      break;
    case MsgType::kGetBaseline:
      send(baseline_);
      break;
    case MsgType::kClearBaseline: {
      capture_.cancel();
      const uint16_t id = baseline_.id;
      baseline_ = msg::Baseline{};
      baseline_.id = id;  // ids only grow, so a host never confuses two baselines
      baseline_.n = board_.n_channels;
      uint8_t image[kBaselineImageSize];
      if (!hal_.storage_write(image, pack_baseline(baseline_, image))) {
        nak(static_cast<uint8_t>(c.type), NakCode::kStorageFailed);
        break;
      }
      update_timer();
      ack(c.type);
      break;
    }
    case MsgType::kSetSettleUs:
      if (c.set_settle_us.settle_us > kSettleUsMax) {
        ++stats_.rx_rejected;
        nak(static_cast<uint8_t>(c.type), NakCode::kOutOfRange, kSettleUsMax);
      } else {
        settle_us_ = c.set_settle_us.settle_us;
        ack(c.type, settle_us_);
      }
      break;
    case MsgType::kGetStats:
      send(stats_);
      break;
    case MsgType::kResetStats:
      stats_ = msg::Stats{};
      ack(c.type);
      break;
    case MsgType::kModelBegin:
    case MsgType::kModelChunk:
    case MsgType::kModelCommit:
    case MsgType::kSetOutput:
      handle_model(c);
      break;
    case MsgType::kRunDiag:
      handle_diag(c.run_diag);
      break;
    default:
      ++stats_.rx_rejected;
      nak(static_cast<uint8_t>(c.type), NakCode::kUnknownType);
  }
}

void Device::handle_diag(const msg::RunDiag& d) {
  const uint8_t type = static_cast<uint8_t>(MsgType::kRunDiag);
  if (streaming_ || capture_.active()) {  // the scans own the banks: never two sensors on one input
    nak(type, NakCode::kBusy);
    return;
  }
  const uint8_t reads = d.reads == 0 ? kDiagReadsDefault : d.reads;
  if (reads < kDiagReadsMin || reads > kDiagReadsMax) {
    ++stats_.rx_rejected;
    nak(type, NakCode::kOutOfRange, kDiagReadsMax);
    return;
  }
  msg::Diag report;
  run_diag(hal_, board_, reads, oversampling_, report);
  send(report);
}

void Device::handle_model(const msg::Command& c) {
  switch (c.type) {
    case MsgType::kModelBegin:
      reply(c.type, model_.begin(c.model_begin.total_bytes));
      break;
    case MsgType::kModelChunk:
      reply(c.type, model_.chunk(c.model_chunk.offset, c.model_chunk.data, c.model_chunk.len));
      break;
    case MsgType::kModelCommit:
      reply(c.type, model_.commit(board_));
      break;
    default: {  // SET_OUTPUT
      const uint8_t out = c.set_output.output;
      const uint8_t known = wire::output::kData | wire::output::kAngles;
      if (out == 0 || (out & ~known) != 0) {
        reply(c.type, SlotResult::refuse(NakCode::kOutOfRange, known));
      } else if ((out & wire::output::kAngles) && !model_.ready()) {
        reply(c.type, SlotResult::refuse(NakCode::kNoModel, 0));
      } else if (streaming_ && out != output_) {
        reply(c.type, SlotResult::refuse(NakCode::kBusy, 0));  // the link budget was set at START
      } else {
        output_ = out;
        reply(c.type, SlotResult::accept(output_));
      }
    }
  }
}

void Device::reply(MsgType type, const SlotResult& r) {
  if (r.ok) {
    ack(type, r.value);
  } else {
    ++stats_.rx_rejected;
    nak(static_cast<uint8_t>(type), r.code, r.value);
  }
}

void Device::handle_start(const msg::Start& s) {
  const uint8_t type = static_cast<uint8_t>(MsgType::kStart);
  if (output_ & wire::output::kAngles) {
    if (!model_.ready()) {
      reply(MsgType::kStart, SlotResult::refuse(NakCode::kNoModel, 0));
      return;
    }
    if (s.rate_hz != model_.rate_hz()) {  // the model's dilations count frames at its own rate
      reply(MsgType::kStart, SlotResult::refuse(NakCode::kModelMismatch, 2u << 24 | model_.rate_hz()));
      return;
    }
  }
  if (s.rate_hz < board_.rate_min || s.rate_hz > board_.rate_max) {
    ++stats_.rx_rejected;
    nak(type, NakCode::kOutOfRange, board_.rate_max);
    return;
  }
  if (s.oversampling != 0 && !oversampling_supported(s.oversampling)) {
    ++stats_.rx_rejected;
    nak(type, NakCode::kOutOfRange, 0);
    return;
  }
  const uint16_t fits = max_rate_on_link();
  if (s.rate_hz > fits) {
    ++stats_.rx_rejected;
    nak(type, NakCode::kRateExceedsLink, fits);
    return;
  }
  if (s.oversampling != 0) {
    oversampling_ = s.oversampling;
    hal_.set_oversampling(oversampling_);
  }
  rate_hz_ = s.rate_hz;
  streaming_ = true;
  model_.reset();  // a new stream: the model's history starts empty, as the host's step model does
  pending_dropped_ = 0;
  pending_overrun_ = false;
  update_timer();
  ack(MsgType::kStart, rate_hz_);
}

void Device::handle_capture(const msg::CaptureBaseline& c) {
  const uint8_t type = static_cast<uint8_t>(MsgType::kCaptureBaseline);
  if (capture_.active()) {
    nak(type, NakCode::kBusy);
    return;
  }
  if (c.frames == 0 || c.frames > 4096 || c.max_spread == 0) {
    ++stats_.rx_rejected;
    nak(type, NakCode::kOutOfRange, 4096);
    return;
  }
  capture_.begin(c.frames, c.max_spread, board_.n_channels);
  update_timer();  // scans run even when not streaming
  ack(MsgType::kCaptureBaseline, c.frames);
}

void Device::finish_capture() {
  uint8_t worst_channel;
  uint16_t worst_spread;
  const uint8_t type = static_cast<uint8_t>(MsgType::kCaptureBaseline);
  if (!capture_.accepted(worst_channel, worst_spread)) {
    nak(type, NakCode::kBaselineMoved, (static_cast<uint32_t>(worst_channel) << 16) | worst_spread);
  } else {
    msg::Baseline b;
    capture_.result(b);
    b.id = static_cast<uint16_t>(baseline_.id + 1);
    b.valid = 1;
    uint8_t image[kBaselineImageSize];
    if (!hal_.storage_write(image, pack_baseline(b, image))) {
      nak(type, NakCode::kStorageFailed);
    } else {
      baseline_ = b;
      send(baseline_);
    }
  }
  update_timer();
}

void Device::on_scan_ticks(uint32_t ticks) {
  if (ticks == 0 || (!streaming_ && !capture_.active())) return;
  scan_and_send(ticks - 1);
}

void Device::scan_and_send(uint32_t missed) {
  if (missed > 0) {
    stats_.scan_overruns += missed;
    if (streaming_) {
      seq_ += missed;  // missed slots keep their numbers: the time base never shifts
      const uint32_t sum = pending_dropped_ + missed;
      pending_dropped_ = static_cast<uint16_t>(sum > 0xFFFF ? 0xFFFF : sum);
      stats_.frames_dropped += missed;
    }
    pending_overrun_ = true;
  }
  const uint32_t t0 = hal_.micros();
  scan_board(hal_, board_, settle_us_, raw_);
  ++stats_.frames_scanned;
  const uint32_t elapsed = hal_.micros() - t0;
  if (rate_hz_ > 0 && elapsed > 1000000u / rate_hz_) {
    ++stats_.scan_overruns;
    pending_overrun_ = true;
  }
  const bool was_capturing = capture_.active();
  const bool capture_done = capture_.add(raw_);
  if (streaming_) {
    bool sent = true;
    if (output_ & wire::output::kData) sent = send_data(t0, was_capturing);
    if ((output_ & wire::output::kAngles) && model_.ready()) {
      msg::Angles a;  // the model steps on every frame, sent or not: its history stays whole
      a.seq = seq_;
      a.t_us = t0;
      a.model_id = model_.model_id();
      a.n = model_.outputs();
      model_.step(raw_, baseline_.valid ? baseline_.mean : nullptr, a.centideg);
      sent = send(a) && sent;
    }
    if (sent) {
      ++stats_.frames_sent;
      pending_dropped_ = 0;
      pending_overrun_ = false;
    } else {
      ++stats_.frames_dropped;  // host stopped reading: drop whole frames, never block the scan
      if (pending_dropped_ < 0xFFFF) ++pending_dropped_;
    }
  }
  if (streaming_) ++seq_;  // scans for a capture while stopped are not stream slots: no false gaps
  if (capture_done) finish_capture();
}

bool Device::send_data(uint32_t t0, bool was_capturing) {
  msg::Data d;
  d.seq = seq_;
  d.t_us = t0;
  d.baseline_id = baseline_.id;
  d.n = board_.n_channels;
  d.flags = baseline_.valid ? wire::flags::kBaselineApplied : 0;
  if (was_capturing) d.flags |= wire::flags::kCapturing;
  for (uint8_t i = 0; i < d.n; ++i) {
    d.raw[i] = raw_[i];
    if (raw_[i] >= kSaturationThreshold) d.flags |= wire::flags::kSaturated;
  }
  if (pending_dropped_ > 0) d.flags |= wire::flags::kOverflow;
  if (pending_overrun_) d.flags |= wire::flags::kScanOverrun;
  d.dropped = pending_dropped_;
  return send(d);
}

void Device::update_timer() {
  const bool run = streaming_ || capture_.active();
  hal_.set_scan_period_us(run ? 1000000u / rate_hz_ : 0);
}

template <class Message>
bool Device::send(const Message& m) {
  uint8_t frame[kMaxFrame];
  const size_t n = build_frame(m, frame, sizeof(frame));
  if (n == 0 || hal_.link_space() < n) return false;
  hal_.link_write(frame, n);
  return true;
}

void Device::ack(MsgType type, uint32_t value) {
  msg::Ack a;
  a.cmd_type = static_cast<uint8_t>(type);
  a.value = value;
  send(a);
}

void Device::nak(uint8_t type, NakCode code, uint32_t detail) {
  msg::Nak n;
  n.cmd_type = type;
  n.code = static_cast<uint8_t>(code);
  n.detail = detail;
  send(n);
}

void Device::log(wire::LogLevel level, const char* text) {
  msg::Log l;
  l.level = static_cast<uint8_t>(level);
  while (text[l.len] != 0 && l.len < wire::kMaxLogText) {
    l.text[l.len] = text[l.len];
    ++l.len;
  }
  send(l);
}

void Device::send_info() {
  msg::Info info;
  info.fw_major = version_.major;
  info.fw_minor = version_.minor;
  info.fw_patch = version_.patch;
  info.device_kind = static_cast<uint8_t>(board_.kind);
  const LinkInfo link = hal_.link_info();
  info.link = static_cast<uint8_t>(link.kind);
  info.link_bytes_per_s = link.bytes_per_s;
  info.rate_min = board_.rate_min;
  info.rate_max = board_.rate_max;
  info.rate_default = board_.rate_default;
  info.rate_link_max = max_rate_on_link();
  info.rate_current = streaming_ ? rate_hz_ : 0;
  info.settle_us = settle_us_;
  info.oversampling = oversampling_;
  info.grid_rows = board_.grid_rows;
  info.grid_cols = board_.grid_cols;
  info.n = board_.n_channels;
  for (uint8_t i = 0; i < info.n; ++i) info.sensors[i] = board_.sensors[i];
  info.model_id = model_.model_id();
  info.model_capacity = static_cast<uint32_t>(model_.capacity());
  info.output = output_;
  send(info);
}

}  // namespace tf
