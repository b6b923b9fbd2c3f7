#include "model_blob.hpp"

#include <cstring>

#include "bytes.hpp"
#include "crc32.hpp"

namespace tf::model {

const char* blob_error_name(BlobError e) {
  switch (e) {
    case BlobError::kOk:
      return "ok";
    case BlobError::kTooShort:
      return "too_short";
    case BlobError::kBadMagic:
      return "bad_magic";
    case BlobError::kBadVersion:
      return "bad_version";
    case BlobError::kBadCrc:
      return "bad_crc";
    case BlobError::kMisaligned:
      return "misaligned";
    case BlobError::kBadShape:
      return "bad_shape";
  }
  return "unknown";
}

size_t payload_bytes(const Shape& s) {
  const size_t n = s.inputs(), c = s.conv_channels, cc = s.tcn_channels, m = s.map_cells();
  if (n == 0 || n > kMaxInputs || c == 0 || c > kMaxConvChannels || cc == 0 || cc > kMaxTcnChannels) return 0;
  if (s.kernel < 2 || s.kernel > kMaxKernel || s.n_dilations == 0 || s.n_dilations > kMaxDilations) return 0;
  if (s.outputs == 0 || s.outputs > kMaxOutputs) return 0;
  if (s.gap_rows != 0 && s.rows % 2 != 0) return 0;  // the gap sits between two equal bands
  if (s.weight_type != WeightType::kFloat32 && s.weight_type != WeightType::kInt8) return 0;
  if (s.int8() && (cc % 4 != 0 || s.proj_inputs() % 4 != 0)) return 0;  // int8 rows go 4 weights a word
  // a matrix of rows x cols: float32, or int8 and a float scale per row
  const auto matrix = [&s](size_t rows, size_t cols) { return s.int8() ? rows * cols + 4 * rows : 4 * rows * cols; };
  size_t total = 4 * 2 * n;
  total += 4 * (c * 9 + c);             // conv1
  total += 4 * 2 * (c * c * 9 + c);     // conv2, conv3
  total += matrix(cc, c * m) + 4 * cc;  // projection
  for (size_t b = 0; b < s.n_dilations; ++b) {
    if (s.dilations[b] == 0) return 0;
    total += matrix(cc, s.kernel * cc) + 4 * cc;  // taps
  }
  total += 4 * (s.outputs * cc + s.outputs);  // head
  return total;
}

bool peek_total_bytes(const uint8_t* header, size_t len, uint32_t& total) {
  if (len < 12 || std::memcmp(header, kMagic, 4) != 0) return false;
  ByteReader r(header + 8, 4);
  total = r.u32();
  return true;
}

BlobError parse_blob(const uint8_t* blob, size_t len, ModelView& out) {
  if (len < kHeaderBytes + 4) return BlobError::kTooShort;
  if (std::memcmp(blob, kMagic, 4) != 0) return BlobError::kBadMagic;
  ByteReader r(blob + 4, kHeaderBytes - 4);
  const uint16_t version = r.u16(), header = r.u16();
  const uint32_t total = r.u32();
  if (version != kBlobVersion || header != kHeaderBytes) return BlobError::kBadVersion;
  if (total > len || total < kHeaderBytes + 4) return BlobError::kTooShort;
  const uint32_t stored = ByteReader(blob + total - 4, 4).u32();
  if (crc32_ieee(blob, total - 4) != stored) return BlobError::kBadCrc;
  if (reinterpret_cast<uintptr_t>(blob) % alignof(float) != 0) return BlobError::kMisaligned;

  Shape s;
  s.model_id = r.u32();
  s.rate_mhz = r.u32();
  s.rows = r.u8();
  s.cols = r.u8();
  s.gap_rows = r.u8();
  s.conv_channels = r.u8();
  s.tcn_channels = r.u16();
  s.kernel = r.u8();
  s.n_dilations = r.u8();
  for (auto& d : s.dilations) d = r.u8();
  s.outputs = r.u8();
  s.weight_type = static_cast<WeightType>(r.u8());
  const size_t bytes = payload_bytes(s);
  if (bytes == 0 || total != kHeaderBytes + bytes + 4) return BlobError::kBadShape;

  // The payload is little-endian float32 (and int8), as every port here stores them; read in place.
  // Every array's size is a multiple of 4 bytes, so each float array stays aligned.
  const uint8_t* p = blob + kHeaderBytes;
  auto take = [&p](size_t n) {
    const float* at = reinterpret_cast<const float*>(p);
    p += n * sizeof(float);
    return at;
  };
  auto take_q = [&p](size_t n) {
    const int8_t* at = reinterpret_cast<const int8_t*>(p);
    p += n;
    return at;
  };
  const size_t n = s.inputs(), c = s.conv_channels, cc = s.tcn_channels;
  Weights& w = out.w;
  w = Weights{};
  w.in_scale = take(n);
  w.in_offset = take(n);
  for (size_t i = 0; i < 3; ++i) {
    w.conv_w[i] = take(c * (i == 0 ? 1 : c) * 9);
    w.conv_b[i] = take(c);
  }
  if (s.int8()) {
    w.proj_q = take_q(cc * s.proj_inputs());
    w.proj_scale = take(cc);
  } else {
    w.proj_w = take(cc * s.proj_inputs());
  }
  w.proj_b = take(cc);
  for (size_t b = 0; b < s.n_dilations; ++b) {
    if (s.int8()) {
      w.taps_q[b] = take_q(cc * s.kernel * cc);
      w.taps_scale[b] = take(cc);
    } else {
      w.taps_w[b] = take(cc * s.kernel * cc);
    }
    w.taps_b[b] = take(cc);
  }
  w.head_w = take(size_t{s.outputs} * cc);
  w.head_b = take(s.outputs);
  out.shape = s;
  out.blob_bytes = total;
  return BlobError::kOk;
}

}  // namespace tf::model
