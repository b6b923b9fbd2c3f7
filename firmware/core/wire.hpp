// Wire contract of protocol/PROTOCOL.md. Python mirrors it in host/src/telefmg/protocol/wire.py;
// tests/host/test_wire_sync.py checks that the two agree.
#pragma once
#include <cstddef>
#include <cstdint>

namespace tf::wire {

constexpr uint8_t kProtocolVersion = 3;
constexpr size_t kMaxChannels = 64;  // the core's boards: the band's 28, grids up to 8 x 8 (a replay's)
// type + body + crc, before COBS: a DIAG of kMaxChannels inputs and channels, the longest message
// (messages.hpp checks); boards of up to 28 channels never send over 250.
constexpr size_t kMaxPayload = 656;
constexpr size_t kMaxEncoded = kMaxPayload + kMaxPayload / 254 + 1;  // COBS, without delimiter
constexpr size_t kMaxLogText = 200;

enum class MsgType : uint8_t {
  kPing = 0x01,
  kGetInfo = 0x02,
  kStart = 0x03,
  kStop = 0x04,
  kCaptureBaseline = 0x05,
  kGetBaseline = 0x06,
  kClearBaseline = 0x07,
  kSetSettleUs = 0x08,
  kGetStats = 0x09,
  kResetStats = 0x0A,
  kModelBegin = 0x0B,
  kModelChunk = 0x0C,
  kModelCommit = 0x0D,
  kSetOutput = 0x0E,
  kRunDiag = 0x0F,
  kData = 0x81,
  kInfo = 0x82,
  kBaseline = 0x83,
  kAck = 0x84,
  kNak = 0x85,
  kLog = 0x86,
  kStats = 0x87,
  kAngles = 0x88,
  kDiag = 0x89,
};

enum class NakCode : uint8_t {
  kUnknownType = 1,
  kBadLength = 2,
  kOutOfRange = 3,
  kRateExceedsLink = 4,  // detail = highest rate that fits
  kBaselineMoved = 5,    // detail = channel << 16 | spread
  kBusy = 6,
  kBadCrc = 7,
  kFrameTooLong = 8,
  kStorageFailed = 9,
  kBadFraming = 10,
  kModelTooLarge = 11,  // detail = bytes the band can take
  kModelRejected = 12,  // detail = the blob check that failed (model_blob.hpp BlobError)
  kModelMismatch = 13,  // detail = reason << 24 | value: 1 grid (rows << 8 | cols), 2 rate (Hz), 3 memory
  kNoModel = 14,        // angles asked for, no model loaded
};

// SET_OUTPUT bits: what a streaming band sends each frame.
namespace output {
constexpr uint8_t kData = 1u << 0;
constexpr uint8_t kAngles = 1u << 1;
}  // namespace output

constexpr size_t kMaxModelChunk = 240;  // MODEL_CHUNK data bytes
constexpr size_t kMaxAngles = 16;

namespace flags {
constexpr uint8_t kOverflow = 1u << 0;
constexpr uint8_t kSaturated = 1u << 1;
constexpr uint8_t kBaselineApplied = 1u << 2;
constexpr uint8_t kScanOverrun = 1u << 3;
constexpr uint8_t kCapturing = 1u << 4;
}  // namespace flags

enum class DeviceKind : uint8_t { kBand = 1, kGlove = 2 };
enum class LinkKind : uint8_t { kUsb = 1, kBluetooth = 2, kUart = 3 };
enum class LogLevel : uint8_t { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

constexpr uint8_t kNoBank = 0xFF;
constexpr uint16_t kAdcMax = 4095;
constexpr uint8_t kLinkBudgetPercent = 90;  // share of a link's bytes/s DATA may use

// The two devices' grids (board.cpp lays their channels out on them; the host's models are sized by them).
constexpr uint8_t kBandGridRows = 4;  // upper band rows 0-1, lower band rows 2-3
constexpr uint8_t kBandGridCols = 7;
constexpr uint8_t kBandChannels = 28;
constexpr uint8_t kGloveGridRows = 2;  // MCP row, PIP row
constexpr uint8_t kGloveGridCols = 5;
constexpr uint8_t kGloveChannels = 10;
static_assert(kBandChannels == kBandGridRows * kBandGridCols && kBandChannels <= kMaxChannels);
static_assert(kGloveChannels == kGloveGridRows * kGloveGridCols);

}  // namespace tf::wire
