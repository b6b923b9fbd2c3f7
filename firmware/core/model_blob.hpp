// The model blob (.fmgm, protocol/PROTOCOL.md "Model blob"): a streaming TCN's shapes and weights
// (float32, or the projection and dilated taps as int8 with a scale per output row) with a CRC-32.
// Parsed in place: the view points into the blob (flash or the upload area).
#pragma once
#include <cstddef>
#include <cstdint>

namespace tf::model {

constexpr uint8_t kMagic[4] = {'F', 'M', 'G', 'M'};
constexpr uint16_t kBlobVersion = 1;
constexpr size_t kHeaderBytes = 64;
constexpr size_t kMaxInputs = 64;  // cells of the grid: 28 on this band, 64 on an 8x8 one
constexpr size_t kMaxDilations = 8;
constexpr size_t kMaxOutputs = 16;
constexpr size_t kMaxConvChannels = 32;
constexpr size_t kMaxTcnChannels = 256;
constexpr size_t kMaxKernel = 16;

enum class BlobError : uint8_t {
  kOk = 0,
  kTooShort,    // fewer bytes than the header or than the header's total
  kBadMagic,    // not "FMGM"
  kBadVersion,  // a format this firmware does not read
  kBadCrc,      // the CRC-32 over the blob does not match its last 4 bytes
  kMisaligned,  // the blob does not start on a 4-byte boundary (its floats are read in place)
  kBadShape,    // a shape outside the limits above, or a size that does not match the shapes
};

enum class WeightType : uint8_t {
  kFloat32 = 0,
  kInt8 = 1,  // projection and taps int8, per-row float scale; needs inputs of both a multiple of 4
};
const char* blob_error_name(BlobError e);

struct Shape {
  uint8_t rows = 0, cols = 0, gap_rows = 0, conv_channels = 0;
  uint16_t tcn_channels = 0;
  uint8_t kernel = 0, n_dilations = 0;
  uint8_t dilations[kMaxDilations] = {};
  uint8_t outputs = 0;
  WeightType weight_type = WeightType::kFloat32;
  uint32_t model_id = 0;
  uint32_t rate_mhz = 0;  // the sample rate it was trained at, millihertz

  size_t inputs() const { return size_t{rows} * cols; }
  size_t map_cells() const { return (size_t{rows} + gap_rows) * cols; }
  size_t padded_cells() const { return (size_t{rows} + gap_rows + 2) * (size_t{cols} + 2); }  // 1-cell border
  size_t ring_entries(size_t block) const { return (size_t{kernel} - 1) * dilations[block] + 1; }
  size_t proj_inputs() const { return size_t{conv_channels} * map_cells(); }
  bool int8() const { return weight_type == WeightType::kInt8; }
};

// Pointers into the blob, in the order the payload stores them (PROTOCOL.md).
struct Weights {
  const float* in_scale;               // [inputs]: map = count * scale + offset
  const float* in_offset;              // [inputs]
  const float* conv_w[3];              // [c][c_in][3][3], batch norm folded; c_in = 1 for the first
  const float* conv_b[3];              // [c]
  const float* proj_w;                 // [C][c * map_cells] (float32 blobs; nullptr in int8 ones)
  const float* proj_b;                 // [C]
  const float* taps_w[kMaxDilations];  // [C][kernel][C]: output, tap (oldest first), input
  const float* taps_b[kMaxDilations];  // [C]
  // int8 blobs: the same matrices as int8, weight = q * scale[row] (nullptr in float32 ones)
  const int8_t* proj_q;
  const float* proj_scale;  // [C]
  const int8_t* taps_q[kMaxDilations];
  const float* taps_scale[kMaxDilations];  // [C]
  const float* head_w;                     // [outputs][C], the output scaling folded in (degrees)
  const float* head_b;                     // [outputs]
};

struct ModelView {
  Shape shape;
  Weights w;
  uint32_t blob_bytes = 0;
};

// Expected payload size in bytes for a shape and weight type (0 if outside the limits).
size_t payload_bytes(const Shape& s);

// Checks everything (magic, version, size, CRC, alignment, shapes) and fills `out` on success.
BlobError parse_blob(const uint8_t* blob, size_t len, ModelView& out);

// Reads only the header's total size (for an upload that must know how many bytes to expect).
bool peek_total_bytes(const uint8_t* header, size_t len, uint32_t& total);

}  // namespace tf::model
