// Message bodies of protocol/PROTOCOL.md and their (de)serialisers. No heap: fixed arrays.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bytes.hpp"
#include "wire.hpp"

namespace tf::msg {

using wire::kMaxChannels;

// ---- host to device ----
struct Ping {
  uint32_t token = 0;
};
struct Start {
  uint16_t rate_hz = 0;
  uint8_t oversampling = 0;
};
struct CaptureBaseline {
  uint16_t frames = 0;
  uint16_t max_spread = 0;
};
struct SetSettleUs {
  uint16_t settle_us = 0;
};

struct ModelBegin {
  uint32_t total_bytes = 0;
};
struct ModelChunk {
  uint32_t offset = 0;
  uint8_t len = 0;
  uint8_t data[wire::kMaxModelChunk] = {};
};
struct SetOutput {
  uint8_t output = 0;
};
struct RunDiag {
  uint8_t reads = 0;  // samples per channel, kDiagReadsMin..kDiagReadsMax
};

struct Command {
  wire::MsgType type{};
  Ping ping;
  Start start;
  CaptureBaseline capture_baseline;
  SetSettleUs set_settle_us;
  ModelBegin model_begin;
  ModelChunk model_chunk;
  SetOutput set_output;
  RunDiag run_diag;
};

enum class DecodeError : uint8_t { kOk, kUnknownType, kBadLength };
// Decodes `type | body` (CRC already checked and stripped).
DecodeError decode_command(const uint8_t* payload, size_t len, Command& out);

// ---- device to host ----
struct Data {
  uint32_t seq = 0;
  uint32_t t_us = 0;
  uint8_t flags = 0;
  uint16_t baseline_id = 0;
  uint16_t dropped = 0;
  uint8_t n = 0;
  uint16_t raw[kMaxChannels] = {};
};

struct SensorPlace {
  uint8_t bank = 0, input = 0, row = 0, col = 0;
};

struct Info {
  uint8_t protocol_version = wire::kProtocolVersion;
  uint8_t fw_major = 0, fw_minor = 0, fw_patch = 0;
  uint8_t device_kind = 0;
  uint8_t link = 0;
  uint32_t link_bytes_per_s = 0;
  uint16_t rate_min = 0, rate_max = 0, rate_default = 0, rate_link_max = 0, rate_current = 0;
  uint16_t settle_us = 0;
  uint8_t oversampling = 0;
  uint8_t grid_rows = 0, grid_cols = 0;
  uint8_t n = 0;
  SensorPlace sensors[kMaxChannels] = {};
  uint32_t model_id = 0;        // 0: no model
  uint32_t model_capacity = 0;  // bytes MODEL_BEGIN may announce (0: no upload on this port)
  uint8_t output = wire::output::kData;
};

struct Baseline {
  uint16_t id = 0;
  uint16_t frames = 0;
  uint8_t valid = 0;
  uint8_t n = 0;
  uint16_t mean[kMaxChannels] = {};
  uint16_t spread[kMaxChannels] = {};
};

struct Ack {
  uint8_t cmd_type = 0;
  uint32_t value = 0;
};
struct Nak {
  uint8_t cmd_type = 0;
  uint8_t code = 0;
  uint32_t detail = 0;
};

struct Log {
  uint8_t level = 0;
  uint8_t len = 0;
  char text[wire::kMaxLogText] = {};
};

struct Angles {
  uint32_t seq = 0;
  uint32_t t_us = 0;
  uint32_t model_id = 0;
  uint8_t n = 0;
  int16_t centideg[wire::kMaxAngles] = {};
};

// DIAG: what the band's inputs read with no person involved (diag.hpp says how each is taken).
struct Diag {
  uint8_t n_inputs = 0, n = 0, reads = 0;
  uint16_t rail = 0;                   // the ADC reading its own reference (VREFSH): 4095 nominal
  uint16_t bits_and = 0, bits_or = 0;  // over every sample: a stuck ADC bit is set in both or neither
  uint32_t elapsed_us = 0;
  uint16_t off[kMaxChannels] = {};    // by analog input, every bank off
  uint16_t level[kMaxChannels] = {};  // by channel, its bank alone, settled: mean of the samples
  uint16_t lo[kMaxChannels] = {}, hi[kMaxChannels] = {};
  uint16_t settle_us[kMaxChannels] = {};  // by analog input: the longest of its banks
};

struct Stats {
  uint32_t frames_scanned = 0, frames_sent = 0, frames_dropped = 0, scan_overruns = 0;
  uint32_t rx_frames = 0, rx_crc_errors = 0, rx_framing_errors = 0, rx_rejected = 0;
};

// Each writes `type | body` into w; the framer adds CRC and COBS.
void encode(const Data& m, ByteWriter& w);
void encode(const Info& m, ByteWriter& w);
void encode(const Baseline& m, ByteWriter& w);
void encode(const Ack& m, ByteWriter& w);
void encode(const Nak& m, ByteWriter& w);
void encode(const Log& m, ByteWriter& w);
void encode(const Stats& m, ByteWriter& w);
void encode(const Angles& m, ByteWriter& w);
void encode(const Diag& m, ByteWriter& w);

// Size of one encoded DATA frame on the wire (COBS and delimiter included) for n channels.
constexpr size_t data_wire_size(size_t n) {
  const size_t payload = 1 + 4 + 4 + 1 + 2 + 2 + 1 + 2 * n + 2;
  return payload + payload / 254 + 1 + 1;
}

constexpr size_t angles_wire_size(size_t n) {
  const size_t payload = 1 + 4 + 4 + 4 + 1 + 2 * n + 2;
  return payload + payload / 254 + 1 + 1;
}

// Payloads (type + body + crc) of the messages that grow with the board, at kMaxChannels.
constexpr size_t kInfoMaxPayload = 1 + 6 + 4 + 12 + 1 + 3 + 4 * kMaxChannels + 9 + 2;
constexpr size_t kBaselineMaxPayload = 1 + 6 + 4 * kMaxChannels + 2;
constexpr size_t kDiagMaxPayload = 1 + 3 + 6 + 4 + 10 * kMaxChannels + 2;
static_assert(kDiagMaxPayload == wire::kMaxPayload, "the longest message sizes the frame limit");
static_assert(kInfoMaxPayload <= wire::kMaxPayload && kBaselineMaxPayload <= wire::kMaxPayload);

}  // namespace tf::msg
