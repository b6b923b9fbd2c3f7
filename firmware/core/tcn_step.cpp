#include "tcn_step.hpp"

// The step is the firmware's one hot loop: every port builds it at -O3 whatever its size setting
// (Cortex-M7, shipped model: 842k instructions a step at -Os, 590k at -O3).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif

#include <cstring>

namespace tf::model {
namespace {

float relu(float v) { return v > 0.0f ? v : 0.0f; }

// out[o] += sum_j w[o * stride + j] * x[j], eight rows at a time so each input is loaded once per eight.
void dot_rows(const float* w, size_t stride, const float* x, size_t n_in, size_t n_out, float* out) {
  size_t o = 0;
  for (; o + 8 <= n_out; o += 8) {
    const float* r = w + o * stride;
    float a[8] = {};
    for (size_t j = 0; j < n_in; ++j) {
      const float v = x[j];
      for (size_t k = 0; k < 8; ++k) a[k] += r[k * stride + j] * v;
    }
    for (size_t k = 0; k < 8; ++k) out[o + k] += a[k];
  }
  for (; o < n_out; ++o) {
    float a = 0;
    for (size_t j = 0; j < n_in; ++j) a += w[o * stride + j] * x[j];
    out[o] += a;
  }
}

// out = b + w . x for a row-major [n_out][n_in] w.
void linear(const float* w, const float* b, const float* x, size_t n_in, size_t n_out, float* out) {
  for (size_t o = 0; o < n_out; ++o) out[o] = b[o];
  dot_rows(w, n_in, x, n_in, n_out, out);
}

// 3x3 convolution and ReLU on maps stored with a one-cell zero border ([c][rows + 2][cols + 2]), so
// no tap needs a bounds check: out interior = relu(b + sum w * in); out's border is left as it is.
void conv3x3_relu(const float* w, const float* b, const float* in, size_t c_in, size_t c_out, size_t rows, size_t cols,
                  float* out) {
  const size_t pc = cols + 2, plane = (rows + 2) * pc;
  for (size_t o = 0; o < c_out; ++o) {
    float* dst = out + o * plane;
    for (size_t y = 1; y <= rows; ++y)
      for (size_t x = 1; x <= cols; ++x) dst[y * pc + x] = b[o];
    for (size_t i = 0; i < c_in; ++i) {
      const float* k = w + (o * c_in + i) * 9;
      const float k0 = k[0], k1 = k[1], k2 = k[2], k3 = k[3], k4 = k[4], k5 = k[5], k6 = k[6], k7 = k[7], k8 = k[8];
      const float* src = in + i * plane;
      for (size_t y = 1; y <= rows; ++y) {
        const float *up = src + (y - 1) * pc, *mid = up + pc, *down = mid + pc;
        float* row = dst + y * pc;
        for (size_t x = 1; x <= cols; ++x) {
          row[x] += k0 * up[x - 1] + k1 * up[x] + k2 * up[x + 1] + k3 * mid[x - 1] + k4 * mid[x] + k5 * mid[x + 1] +
                    k6 * down[x - 1] + k7 * down[x] + k8 * down[x + 1];
        }
      }
    }
    for (size_t y = 1; y <= rows; ++y)
      for (size_t x = 1; x <= cols; ++x) dst[y * pc + x] = relu(dst[y * pc + x]);
  }
}

}  // namespace

size_t arena_floats(const Shape& s) {
  const size_t padded = s.padded_cells();
  size_t total = 2 * s.inputs() + padded + 2 * size_t{s.conv_channels} * padded +
                 size_t{s.conv_channels} * s.map_cells() + 2 * s.tcn_channels;
  for (size_t b = 0; b < s.n_dilations; ++b) total += s.ring_entries(b) * s.tcn_channels;
  return total;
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
  scale_ = take(s.inputs());
  offset_ = take(s.inputs());
  std::memcpy(scale_, model.w.in_scale, s.inputs() * sizeof(float));
  std::memcpy(offset_, model.w.in_offset, s.inputs() * sizeof(float));
  for (size_t b = 0; b < s.n_dilations; ++b) ring_[b] = take(s.ring_entries(b) * s.tcn_channels);
  const size_t padded = s.padded_cells();
  map_ = take(padded);
  a_ = take(size_t{s.conv_channels} * padded);
  b_ = take(size_t{s.conv_channels} * padded);
  features_ = take(size_t{s.conv_channels} * s.map_cells());
  h_ = take(s.tcn_channels);
  y_ = take(s.tcn_channels);
  model_ = &model;
  reset();
  return true;
}

void TcnStepper::reset() {
  if (!model_) return;
  const Shape& s = model_->shape;
  const size_t padded = s.padded_cells();
  std::memset(map_, 0, padded * sizeof(float));  // the borders and the gap rows stay zero from here on
  std::memset(a_, 0, size_t{s.conv_channels} * padded * sizeof(float));
  std::memset(b_, 0, size_t{s.conv_channels} * padded * sizeof(float));
  for (size_t b = 0; b < s.n_dilations; ++b) {
    std::memset(ring_[b], 0, s.ring_entries(b) * s.tcn_channels * sizeof(float));
    head_[b] = 0;
  }
}

void TcnStepper::step(const float* counts, float* angles) {
  const Shape& s = model_->shape;
  const Weights& w = model_->w;
  const size_t rows = size_t{s.rows} + s.gap_rows, cols = s.cols, cells = s.map_cells();
  const size_t c = s.conv_channels, cc = s.tcn_channels;

  // normalise and place on the padded map, the gap rows between the two bands left zero
  const size_t pc = cols + 2, plane = (rows + 2) * pc;
  const size_t half = s.rows / 2u;
  for (size_t i = 0; i < s.inputs(); ++i) {
    const size_t r = i / cols, col = i % cols;
    const size_t y = (s.gap_rows && r >= half ? r + s.gap_rows : r) + 1;
    map_[y * pc + col + 1] = counts[i] * scale_[i] + offset_[i];
  }

  // frame encoder: conv, then two residual convs (x + relu(conv(x)))
  conv3x3_relu(w.conv_w[0], w.conv_b[0], map_, 1, c, rows, cols, a_);
  for (size_t k = 1; k < 3; ++k) {
    conv3x3_relu(w.conv_w[k], w.conv_b[k], a_, c, c, rows, cols, b_);
    for (size_t i = 0; i < c * plane; ++i) a_[i] += b_[i];  // borders: 0 + 0
  }
  for (size_t i = 0; i < c; ++i)  // the interior, in the projection's (channel, row, col) order
    for (size_t y = 0; y < rows; ++y)
      std::memcpy(features_ + (i * rows + y) * cols, a_ + i * plane + (y + 1) * pc + 1, cols * sizeof(float));
  linear(w.proj_w, w.proj_b, features_, c * cells, cc, h_);

  // causal dilated blocks: h + relu(taps . [h(t - (k-1)d), ..., h(t - d), h(t)])
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b), d = s.dilations[b];
    float* ring = ring_[b];
    std::memcpy(ring + head_[b] * cc, h_, cc * sizeof(float));
    const float* bias = w.taps_b[b];
    for (size_t o = 0; o < cc; ++o) y_[o] = bias[o];
    for (size_t t = 0; t < s.kernel; ++t) {
      const size_t back = (s.kernel - 1 - t) * d;
      const float* past = ring + ((head_[b] + entries - back) % entries) * cc;
      dot_rows(w.taps_w[b] + t * cc, size_t{s.kernel} * cc, past, cc, cc, y_);
    }
    for (size_t o = 0; o < cc; ++o) h_[o] += relu(y_[o]);
    head_[b] = static_cast<uint16_t>((head_[b] + 1) % entries);
  }
  linear(w.head_w, w.head_b, h_, cc, s.outputs, angles);
}

}  // namespace tf::model
