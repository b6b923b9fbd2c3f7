#include "baseline.hpp"

#include "bytes.hpp"
#include "crc16.hpp"

namespace tf {
namespace {
constexpr uint32_t kMagic = 0x4C534254;  // "TBSL"
constexpr uint8_t kImageVersion = 2;     // n slots (1: always 28)
}  // namespace

void BaselineCapture::begin(uint16_t frames, uint16_t max_spread, uint8_t n_channels) {
  frames_ = remaining_ = frames;
  max_spread_ = max_spread;
  n_ = n_channels;
  for (uint8_t i = 0; i < n_; ++i) {
    sum_[i] = 0;
    min_[i] = 0xFFFF;
    max_[i] = 0;
  }
}

bool BaselineCapture::add(const uint16_t* raw) {
  if (remaining_ == 0) return false;
  for (uint8_t i = 0; i < n_; ++i) {
    sum_[i] += raw[i];
    if (raw[i] < min_[i]) min_[i] = raw[i];
    if (raw[i] > max_[i]) max_[i] = raw[i];
  }
  return --remaining_ == 0;
}

bool BaselineCapture::accepted(uint8_t& worst_channel, uint16_t& worst_spread) const {
  worst_channel = 0;
  worst_spread = 0;
  for (uint8_t i = 0; i < n_; ++i) {
    const uint16_t spread = static_cast<uint16_t>(max_[i] - min_[i]);
    if (spread > worst_spread) {
      worst_spread = spread;
      worst_channel = i;
    }
  }
  return worst_spread <= max_spread_;
}

void BaselineCapture::result(msg::Baseline& out) const {
  out.frames = frames_;
  out.n = n_;
  for (uint8_t i = 0; i < n_; ++i) {
    out.mean[i] = static_cast<uint16_t>((sum_[i] + frames_ / 2) / frames_);
    out.spread[i] = static_cast<uint16_t>(max_[i] - min_[i]);
  }
}

size_t pack_baseline(const msg::Baseline& b, uint8_t* out) {
  const uint8_t n = b.n < wire::kMaxChannels ? b.n : static_cast<uint8_t>(wire::kMaxChannels);
  ByteWriter w(out, baseline_image_size(n));
  w.u32(kMagic);
  w.u8(kImageVersion);
  w.u16(b.id);
  w.u16(b.frames);
  w.u8(b.valid);
  w.u8(n);
  for (size_t i = 0; i < n; ++i) w.u16(b.mean[i]);
  for (size_t i = 0; i < n; ++i) w.u16(b.spread[i]);
  w.u16(crc16_ccitt_false(out, w.size()));
  return w.size();
}

bool unpack_baseline(const uint8_t* in, size_t len, uint8_t expected_channels, msg::Baseline& out) {
  if (len < kBaselineHeaderSize) return false;
  ByteReader r(in, len);
  if (r.u32() != kMagic) return false;
  const uint8_t version = r.u8();
  msg::Baseline b;
  b.id = r.u16();
  b.frames = r.u16();
  b.valid = r.u8();
  b.n = r.u8();
  if (b.n != expected_channels || b.n > wire::kMaxChannels) return false;
  const size_t slots = version == 1 ? kBaselineV1Slots : version == kImageVersion ? b.n : 0;
  if (slots < b.n || len < baseline_image_size(slots)) return false;
  const size_t body = baseline_image_size(slots) - 2;
  const uint16_t stored = static_cast<uint16_t>(in[body] | (in[body + 1] << 8));
  if (crc16_ccitt_false(in, body) != stored) return false;
  for (size_t i = 0; i < slots; ++i) {
    const uint16_t v = r.u16();
    if (i < b.n) b.mean[i] = v;
  }
  for (size_t i = 0; i < slots; ++i) {
    const uint16_t v = r.u16();
    if (i < b.n) b.spread[i] = v;
  }
  out = b;
  return r.ok();
}

}  // namespace tf
