#include "tcn_step.hpp"

#include <cstring>

namespace tf::model {
namespace {

float relu(float v) { return v > 0.0f ? v : 0.0f; }

// out[o] = b[o] + sum_j w[o][j] * x[j], four outputs at a time so each input is loaded once per four.
void linear(const float* w, const float* b, const float* x, size_t n_in, size_t n_out, float* out) {
  size_t o = 0;
  for (; o + 4 <= n_out; o += 4) {
    const float *w0 = w + o * n_in, *w1 = w0 + n_in, *w2 = w1 + n_in, *w3 = w2 + n_in;
    float a0 = b[o], a1 = b[o + 1], a2 = b[o + 2], a3 = b[o + 3];
    for (size_t j = 0; j < n_in; ++j) {
      const float v = x[j];
      a0 += w0[j] * v;
      a1 += w1[j] * v;
      a2 += w2[j] * v;
      a3 += w3[j] * v;
    }
    out[o] = a0;
    out[o + 1] = a1;
    out[o + 2] = a2;
    out[o + 3] = a3;
  }
  for (; o < n_out; ++o) {
    float a = b[o];
    for (size_t j = 0; j < n_in; ++j) a += w[o * n_in + j] * x[j];
    out[o] = a;
  }
}

// 3x3 convolution, zero padding 1, then ReLU: in [c_in][h][w] -> out [c_out][h][w].
void conv3x3_relu(const float* w, const float* b, const float* in, size_t c_in, size_t c_out, size_t rows, size_t cols,
                  float* out) {
  for (size_t o = 0; o < c_out; ++o) {
    for (size_t y = 0; y < rows; ++y) {
      for (size_t x = 0; x < cols; ++x) {
        float acc = b[o];
        for (size_t i = 0; i < c_in; ++i) {
          const float* k = w + (o * c_in + i) * 9;
          const float* plane = in + i * rows * cols;
          for (size_t dy = 0; dy < 3; ++dy) {
            const size_t yy = y + dy;  // row y + dy - 1, shifted by one so it stays unsigned
            if (yy < 1 || yy > rows) continue;
            for (size_t dx = 0; dx < 3; ++dx) {
              const size_t xx = x + dx;
              if (xx < 1 || xx > cols) continue;
              acc += k[dy * 3 + dx] * plane[(yy - 1) * cols + (xx - 1)];
            }
          }
        }
        out[(o * rows + y) * cols + x] = relu(acc);
      }
    }
  }
}

}  // namespace

size_t arena_floats(const Shape& s) {
  size_t total = 2 * s.inputs() + s.map_cells() + 2 * size_t{s.conv_channels} * s.map_cells() + 2 * s.tcn_channels;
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
  map_ = take(s.map_cells());
  a_ = take(size_t{s.conv_channels} * s.map_cells());
  b_ = take(size_t{s.conv_channels} * s.map_cells());
  h_ = take(s.tcn_channels);
  y_ = take(s.tcn_channels);
  model_ = &model;
  reset();
  return true;
}

void TcnStepper::reset() {
  if (!model_) return;
  const Shape& s = model_->shape;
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

  // normalise and place on the map, zero rows between the two bands
  std::memset(map_, 0, cells * sizeof(float));
  const size_t half = s.rows / 2u;
  for (size_t i = 0; i < s.inputs(); ++i) {
    const size_t r = i / cols, col = i % cols;
    const size_t at = (s.gap_rows && r >= half ? r + s.gap_rows : r) * cols + col;
    map_[at] = counts[i] * scale_[i] + offset_[i];
  }

  // frame encoder: conv, then two residual convs (x + relu(conv(x)))
  conv3x3_relu(w.conv_w[0], w.conv_b[0], map_, 1, c, rows, cols, a_);
  for (size_t k = 1; k < 3; ++k) {
    conv3x3_relu(w.conv_w[k], w.conv_b[k], a_, c, c, rows, cols, b_);
    for (size_t i = 0; i < c * cells; ++i) a_[i] += b_[i];
  }
  linear(w.proj_w, w.proj_b, a_, c * cells, cc, h_);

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
      // y += W[:, t, :] . past, four outputs at a time
      const float* wt = w.taps_w[b] + t * cc;
      const size_t stride = size_t{s.kernel} * cc;
      size_t o = 0;
      for (; o + 4 <= cc; o += 4) {
        const float *w0 = wt + o * stride, *w1 = w0 + stride, *w2 = w1 + stride, *w3 = w2 + stride;
        float a0 = 0, a1 = 0, a2 = 0, a3 = 0;
        for (size_t j = 0; j < cc; ++j) {
          const float v = past[j];
          a0 += w0[j] * v;
          a1 += w1[j] * v;
          a2 += w2[j] * v;
          a3 += w3[j] * v;
        }
        y_[o] += a0;
        y_[o + 1] += a1;
        y_[o + 2] += a2;
        y_[o + 3] += a3;
      }
      for (; o < cc; ++o) {
        float a = 0;
        for (size_t j = 0; j < cc; ++j) a += wt[o * stride + j] * past[j];
        y_[o] += a;
      }
    }
    for (size_t o = 0; o < cc; ++o) h_[o] += relu(y_[o]);
    head_[b] = static_cast<uint16_t>((head_[b] + 1) % entries);
  }
  linear(w.head_w, w.head_b, h_, cc, s.outputs, angles);
}

}  // namespace tf::model
