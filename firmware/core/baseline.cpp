#include "baseline.hpp"

#include "bytes.hpp"
#include "crc16.hpp"

namespace tf {
namespace {
constexpr uint32_t kMagic = 0x4C534254;  // "TBSL"
constexpr uint8_t kImageVersion = 1;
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
  ByteWriter w(out, kBaselineImageSize);
  w.u32(kMagic);
  w.u8(kImageVersion);
  w.u16(b.id);
  w.u16(b.frames);
  w.u8(b.valid);
  w.u8(b.n);
  for (size_t i = 0; i < wire::kMaxChannels; ++i) w.u16(i < b.n ? b.mean[i] : 0);
  for (size_t i = 0; i < wire::kMaxChannels; ++i) w.u16(i < b.n ? b.spread[i] : 0);
  w.u16(crc16_ccitt_false(out, w.size()));
  return w.size();
}

bool unpack_baseline(const uint8_t* in, uint8_t expected_channels, msg::Baseline& out) {
  const size_t body = kBaselineImageSize - 2;
  const uint16_t stored = static_cast<uint16_t>(in[body] | (in[body + 1] << 8));
  if (crc16_ccitt_false(in, body) != stored) return false;
  ByteReader r(in, body);
  if (r.u32() != kMagic || r.u8() != kImageVersion) return false;
  msg::Baseline b;
  b.id = r.u16();
  b.frames = r.u16();
  b.valid = r.u8();
  b.n = r.u8();
  if (b.n != expected_channels) return false;
  for (size_t i = 0; i < wire::kMaxChannels; ++i) {
    const uint16_t v = r.u16();
    if (i < b.n) b.mean[i] = v;
  }
  for (size_t i = 0; i < wire::kMaxChannels; ++i) {
    const uint16_t v = r.u16();
    if (i < b.n) b.spread[i] = v;
  }
  out = b;
  return r.ok();
}

}  // namespace tf
