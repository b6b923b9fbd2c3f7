#include "tcn_step.hpp"

#include <cstring>

#include "tcn_kernels.hpp"

namespace tf::model {
namespace {

using namespace kernels;

// int8 blobs run the encoder's second and third convolutions in integers (int16 SMLAD): weights to
// +-5461 a channel, so that 8-channel maps quantize to the same +-5461 and a 3x3 window sums in int32
// (with 32 channels the maps get 11 bits).
constexpr int32_t kConvWeightPeak = 5461;
constexpr int32_t kInt8Peak = 128;

size_t round4(size_t n) { return (n + 3) & ~size_t{3}; }

size_t halves(size_t int16s) { return (int16s + 1) / 2; }  // floats of arena an int16 array takes

}  // namespace

size_t arena_floats(const Shape& s) {
  const size_t padded = s.padded_cells(), c = s.conv_channels, cc = s.tcn_channels;
  size_t total = 2 * s.inputs() + padded + 2 * c * padded + s.proj_inputs() + 2 * cc;
  if (s.int8()) {
    total += halves(s.proj_inputs());                                           // quantized features
    total += 2 * (halves(c * 9 * round4(c)) + c) + halves(padded * round4(c));  // integer convs, their map
  }
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b);
    total += s.int8() ? halves(entries * cc) + entries : entries * cc;
  }
  return total;
}

size_t fast_arena_floats(const Shape& s) {
  if (!s.int8()) return arena_floats(s);
  const size_t cc = s.tcn_channels;
  return arena_floats(s) + halves(cc * s.proj_inputs()) + s.n_dilations * halves(cc * s.kernel * cc);
}

bool TcnStepper::bind(const ModelView& model, float* arena, size_t arena_len) {
  model_ = nullptr;
  const Shape& s = model.shape;
  if (arena == nullptr || arena_len < arena_floats(s)) return false;
  float* p = arena;
  auto take = [&p](size_t n) {
    float* at = p;
    p += n;
    return at;
  };
  auto take_i16 = [&take](size_t n) { return reinterpret_cast<int16_t*>(take(halves(n))); };
  const size_t c = s.conv_channels, cc = s.tcn_channels, c4 = round4(c);
  scale_ = take(s.inputs());
  offset_ = take(s.inputs());
  std::memcpy(scale_, model.w.in_scale, s.inputs() * sizeof(float));
  std::memcpy(offset_, model.w.in_offset, s.inputs() * sizeof(float));
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b);
    if (s.int8()) {
      ring_q_[b] = take_i16(entries * cc);
      ring_scale_[b] = take(entries);
    } else {
      ring_[b] = take(entries * cc);
    }
  }
  const size_t padded = s.padded_cells();
  map_ = take(padded);
  a_ = take(c * padded);
  b_ = take(c * padded);
  features_ = take(s.proj_inputs());
  h_ = take(cc);
  y_ = take(cc);
  proj16_ = nullptr;
  for (auto& t : taps16_) t = nullptr;
  if (s.int8()) {
    features_q_ = take_i16(s.proj_inputs());
    map_q_ = take_i16(padded * c4);
    for (size_t k = 0; k < 2; ++k) {
      conv_q_[k] = take_i16(c * 9 * c4);
      conv_scale_[k] = take(c);
      quantize_conv_weights(model.w.conv_w[k + 1], c, c4, kConvWeightPeak, conv_q_[k], conv_scale_[k]);
    }
    if (arena_len >= fast_arena_floats(s)) {  // the int8 matrices widened once: 13 instructions a 16 MACs, not 21
      const size_t n = s.proj_inputs(), row = size_t{s.kernel} * cc;
      proj16_ = take_i16(cc * n);
      for (size_t o = 0; o < cc; ++o) widen_row(model.w.proj_q + o * n, n, proj16_ + o * n);
      for (size_t b = 0; b < s.n_dilations; ++b) {
        taps16_[b] = take_i16(cc * row);
        for (size_t o = 0; o < cc; ++o) widen_row(model.w.taps_q[b] + o * row, row, taps16_[b] + o * row);
      }
    }
  }
  model_ = &model;
  reset();
  return true;
}

void TcnStepper::reset() {
  if (!model_) return;
  const Shape& s = model_->shape;
  const size_t padded = s.padded_cells(), c = s.conv_channels;
  std::memset(map_, 0, padded * sizeof(float));  // the borders and the gap rows stay zero from here on
  std::memset(a_, 0, c * padded * sizeof(float));
  std::memset(b_, 0, c * padded * sizeof(float));
  if (s.int8()) std::memset(map_q_, 0, padded * round4(c) * sizeof(int16_t));
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b);
    if (s.int8()) {
      std::memset(ring_q_[b], 0, entries * s.tcn_channels * sizeof(int16_t));
      std::memset(ring_scale_[b], 0, entries * sizeof(float));
    } else {
      std::memset(ring_[b], 0, entries * s.tcn_channels * sizeof(float));
    }
    head_[b] = 0;
  }
}

void TcnStepper::encode() {
  const Shape& s = model_->shape;
  const Weights& w = model_->w;
  const size_t rows = size_t{s.rows} + s.gap_rows, cols = s.cols, c = s.conv_channels;
  const float peak = conv3x3_relu(w.conv_w[0], w.conv_b[0], map_, 1, c, rows, cols, nullptr, a_);
  if (s.int8()) {  // x + relu(conv(x)), twice, in integers
    const size_t c4 = round4(c);
    const int32_t limit = quantize_limit(9 * c4, kConvWeightPeak);
    float x_scale = quantize_channels_last(a_, peak, c, rows, cols, c4, limit, map_q_);
    const float peak2 =
        conv3x3_relu_i16(conv_q_[0], conv_scale_[0], w.conv_b[1], map_q_, x_scale, c4, c, rows, cols, a_, b_);
    x_scale = quantize_channels_last(b_, peak2, c, rows, cols, c4, limit, map_q_);
    conv3x3_relu_i16(conv_q_[1], conv_scale_[1], w.conv_b[2], map_q_, x_scale, c4, c, rows, cols, b_, a_);
  } else {
    conv3x3_relu(w.conv_w[1], w.conv_b[1], a_, c, c, rows, cols, a_, b_);
    conv3x3_relu(w.conv_w[2], w.conv_b[2], b_, c, c, rows, cols, b_, a_);
  }
  const size_t pc = cols + 2, plane = (rows + 2) * pc;
  for (size_t i = 0; i < c; ++i)  // the interior, in the projection's (channel, row, col) order
    for (size_t y = 0; y < rows; ++y)
      std::memcpy(features_ + (i * rows + y) * cols, a_ + i * plane + (y + 1) * pc + 1, cols * sizeof(float));
}

// out += row_scale * sum_t x_scale[t] * (W_t . x[t]) for an int8 matrix: its int16 copy when bind
// made one, else the int8 rows in place.
void TcnStepper::dot_q(const int8_t* w8, const int16_t* w16, size_t stride, const int16_t* const* x,
                       const float* x_scale, size_t taps, size_t n, const float* row_scale, float* out) {
  const size_t n_out = model_->shape.tcn_channels;
  if (w16) {
    dot_taps_i16(w16, stride, x, x_scale, taps, n, n_out, row_scale, out);
  } else {
    dot_taps_i8(w8, stride, x, x_scale, taps, n, n_out, row_scale, out);
  }
}

void TcnStepper::step(const float* counts, float* angles) {
  const Shape& s = model_->shape;
  const Weights& w = model_->w;
  const size_t cols = s.cols, cc = s.tcn_channels, n_proj = s.proj_inputs();

  // normalise and place on the padded map, the gap rows between the two bands left zero
  const size_t pc = cols + 2, half = s.rows / 2u;
  for (size_t i = 0; i < s.inputs(); ++i) {
    const size_t r = i / cols, col = i % cols;
    const size_t y = (s.gap_rows && r >= half ? r + s.gap_rows : r) + 1;
    map_[y * pc + col + 1] = counts[i] * scale_[i] + offset_[i];
  }

  encode();  // frame encoder: conv, then two residual convs (x + relu(conv(x)))
  if (s.int8()) {
    for (size_t o = 0; o < cc; ++o) h_[o] = w.proj_b[o];
    const float scale = quantize_pairs(features_, n_proj, quantize_limit(n_proj, kInt8Peak), features_q_);
    const int16_t* x = features_q_;
    dot_q(w.proj_q, proj16_, n_proj, &x, &scale, 1, n_proj, w.proj_scale, h_);
  } else {
    linear(w.proj_w, w.proj_b, features_, n_proj, cc, h_);
  }

  // causal dilated blocks: h + relu(taps . [h(t - (k-1)d), ..., h(t - d), h(t)])
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b), d = s.dilations[b], row = size_t{s.kernel} * cc;
    const float* bias = w.taps_b[b];
    for (size_t o = 0; o < cc; ++o) y_[o] = bias[o];
    if (s.int8()) {
      int16_t* ring = ring_q_[b];
      ring_scale_[b][head_[b]] = quantize_pairs(h_, cc, quantize_limit(cc, kInt8Peak), ring + head_[b] * cc);
      const int16_t* x[kMaxKernel];
      float x_scale[kMaxKernel];
      for (size_t t = 0; t < s.kernel; ++t) {
        const size_t at = (head_[b] + entries - (s.kernel - 1 - t) * d) % entries;
        x[t] = ring + at * cc;
        x_scale[t] = ring_scale_[b][at];
      }
      dot_q(w.taps_q[b], taps16_[b], row, x, x_scale, s.kernel, cc, w.taps_scale[b], y_);
    } else {
      float* ring = ring_[b];
      std::memcpy(ring + head_[b] * cc, h_, cc * sizeof(float));
      for (size_t t = 0; t < s.kernel; ++t) {
        const size_t at = (head_[b] + entries - (s.kernel - 1 - t) * d) % entries;
        dot_rows(w.taps_w[b] + t * cc, row, ring + at * cc, cc, cc, y_);
      }
    }
    for (size_t o = 0; o < cc; ++o) h_[o] += relu(y_[o]);
    head_[b] = static_cast<uint16_t>((head_[b] + 1) % entries);
  }
  linear(w.head_w, w.head_b, h_, cc, s.outputs, angles);
}

}  // namespace tf::model
