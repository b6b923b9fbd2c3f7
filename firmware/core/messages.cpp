#include "messages.hpp"

namespace tf::msg {

using wire::MsgType;

namespace {
// A channel-indexed u16 array of n entries, never past the struct's kMaxChannels.
void put_u16s(ByteWriter& w, const uint16_t* values, uint8_t n) {
  for (uint8_t i = 0; i < n && i < kMaxChannels; ++i) w.u16(values[i]);
}
}  // namespace

DecodeError decode_command(const uint8_t* payload, size_t len, Command& out) {
  if (len == 0) return DecodeError::kBadLength;
  ByteReader r(payload + 1, len - 1);
  out.type = static_cast<MsgType>(payload[0]);
  switch (out.type) {
    case MsgType::kPing:
      out.ping.token = r.u32();
      break;
    case MsgType::kStart:
      out.start.rate_hz = r.u16();
      out.start.oversampling = r.u8();
      break;
    case MsgType::kCaptureBaseline:
      out.capture_baseline.frames = r.u16();
      out.capture_baseline.max_spread = r.u16();
      break;
    case MsgType::kSetSettleUs:
      out.set_settle_us.settle_us = r.u16();
      break;
    case MsgType::kModelBegin:
      out.model_begin.total_bytes = r.u32();
      break;
    case MsgType::kModelChunk: {
      out.model_chunk.offset = r.u32();
      if (len < 1 + 4 + 1 || len > 1 + 4 + wire::kMaxModelChunk) return DecodeError::kBadLength;
      out.model_chunk.len = static_cast<uint8_t>(len - 5);
      for (uint8_t i = 0; i < out.model_chunk.len; ++i) out.model_chunk.data[i] = r.u8();
      break;
    }
    case MsgType::kSetOutput:
      out.set_output.output = r.u8();
      break;
    case MsgType::kRunDiag:
      out.run_diag.reads = r.u8();
      break;
    case MsgType::kModelCommit:
    case MsgType::kGetInfo:
    case MsgType::kStop:
    case MsgType::kGetBaseline:
    case MsgType::kClearBaseline:
    case MsgType::kGetStats:
    case MsgType::kResetStats:
      break;
    default:
      return DecodeError::kUnknownType;
  }
  return (r.ok() && r.at_end()) ? DecodeError::kOk : DecodeError::kBadLength;
}

void encode(const Data& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kData));
  w.u32(m.seq);
  w.u32(m.t_us);
  w.u8(m.flags);
  w.u16(m.baseline_id);
  w.u16(m.dropped);
  w.u8(m.n);
  put_u16s(w, m.raw, m.n);
}

void encode(const Info& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kInfo));
  w.u8(m.protocol_version);
  w.u8(m.fw_major);
  w.u8(m.fw_minor);
  w.u8(m.fw_patch);
  w.u8(m.device_kind);
  w.u8(m.link);
  w.u32(m.link_bytes_per_s);
  w.u16(m.rate_min);
  w.u16(m.rate_max);
  w.u16(m.rate_default);
  w.u16(m.rate_link_max);
  w.u16(m.rate_current);
  w.u16(m.settle_us);
  w.u8(m.oversampling);
  w.u8(m.grid_rows);
  w.u8(m.grid_cols);
  w.u8(m.n);
  for (uint8_t i = 0; i < m.n && i < kMaxChannels; ++i) {
    w.u8(m.sensors[i].bank);
    w.u8(m.sensors[i].input);
    w.u8(m.sensors[i].row);
    w.u8(m.sensors[i].col);
  }
  w.u32(m.model_id);
  w.u32(m.model_capacity);
  w.u8(m.output);
}

void encode(const Baseline& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kBaseline));
  w.u16(m.id);
  w.u16(m.frames);
  w.u8(m.valid);
  w.u8(m.n);
  put_u16s(w, m.mean, m.n);
  put_u16s(w, m.spread, m.n);
}

void encode(const Ack& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kAck));
  w.u8(m.cmd_type);
  w.u32(m.value);
}

void encode(const Nak& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kNak));
  w.u8(m.cmd_type);
  w.u8(m.code);
  w.u32(m.detail);
}

void encode(const Log& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kLog));
  w.u8(m.level);
  for (uint8_t i = 0; i < m.len && i < wire::kMaxLogText; ++i) w.u8(static_cast<uint8_t>(m.text[i]));
}

void encode(const Stats& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kStats));
  const uint32_t fields[] = {m.frames_scanned, m.frames_sent,   m.frames_dropped,    m.scan_overruns,
                             m.rx_frames,      m.rx_crc_errors, m.rx_framing_errors, m.rx_rejected};
  for (uint32_t f : fields) w.u32(f);
}

void encode(const Angles& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kAngles));
  w.u32(m.seq);
  w.u32(m.t_us);
  w.u32(m.model_id);
  w.u8(m.n);
  for (uint8_t i = 0; i < m.n && i < wire::kMaxAngles; ++i) w.u16(static_cast<uint16_t>(m.centideg[i]));
}

void encode(const Diag& m, ByteWriter& w) {
  w.u8(static_cast<uint8_t>(MsgType::kDiag));
  w.u8(m.n_inputs);
  w.u8(m.n);
  w.u8(m.reads);
  w.u16(m.rail);
  w.u16(m.bits_and);
  w.u16(m.bits_or);
  w.u32(m.elapsed_us);
  put_u16s(w, m.off, m.n_inputs);
  put_u16s(w, m.level, m.n);
  put_u16s(w, m.lo, m.n);
  put_u16s(w, m.hi, m.n);
  put_u16s(w, m.settle_us, m.n_inputs);
}

}  // namespace tf::msg
