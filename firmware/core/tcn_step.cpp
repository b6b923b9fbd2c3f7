#include "tcn_step.hpp"

// The step is the firmware's one hot loop: every port builds it at -O3 whatever its size setting
// (Cortex-M7, shipped model: 842k instructions a step at -Os, 590k at -O3).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif

#include <cstring>

#if defined(__ARM_FEATURE_DSP)
#include <arm_acle.h>
#endif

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

// The int8 path's two DSP operations (Cortex-M4/M7 SXTB16, SMLAD), in portable C++ elsewhere: the
// results are integers, so every port computes the same bits.
#if defined(__ARM_FEATURE_DSP)
inline uint32_t sxtb16(uint32_t v) { return __sxtb16(v); }
inline uint32_t sxtb16_odd(uint32_t v) {  // GCC does not fold the rotation into SXTB16 itself
  uint32_t r;
  __asm__("sxtb16 %0, %1, ror #8" : "=r"(r) : "r"(v));
  return r;
}
inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) { return __smlad(a, b, acc); }
#else
inline uint32_t pack16(int32_t lo, int32_t hi) {
  return (static_cast<uint32_t>(lo) & 0xFFFFu) | (static_cast<uint32_t>(hi) << 16);
}
inline uint32_t sxtb16(uint32_t v) { return pack16(static_cast<int8_t>(v), static_cast<int8_t>(v >> 16)); }
inline uint32_t sxtb16_odd(uint32_t v) { return pack16(static_cast<int8_t>(v >> 8), static_cast<int8_t>(v >> 24)); }
inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  return acc + static_cast<int16_t>(a) * static_cast<int16_t>(b) +
         static_cast<int16_t>(a >> 16) * static_cast<int16_t>(b >> 16);
}
#endif

#if defined(__ARM_FEATURE_DSP)
// Four int8 rows against one int16 vector, 4 inputs a pass: LDRD takes x's 4 values, each row one
// word of weights, post-indexed (GCC's own loop spilled a pointer and re-derived the end each pass).
// x must be 4-aligned (LDRD); the same integers as the portable loop.
inline void dot4_m7(const int8_t* r0, const int8_t* r1, const int8_t* r2, const int8_t* r3, const int16_t* x,
                    const int16_t* end, int32_t& a0, int32_t& a1, int32_t& a2, int32_t& a3) {
  if (x == end) return;  // the loop below runs at least once
  uint32_t x02, x13, w, t;
  __asm__ volatile(
      "1:\n\t"
      "ldrd %[x02], %[x13], [%[x]], #8\n\t"
      "ldr %[w], [%[r0]], #4\n\t"
      "sxtb16 %[t], %[w]\n\t"
      "smlad %[a0], %[t], %[x02], %[a0]\n\t"
      "sxtb16 %[t], %[w], ror #8\n\t"
      "smlad %[a0], %[t], %[x13], %[a0]\n\t"
      "ldr %[w], [%[r1]], #4\n\t"
      "sxtb16 %[t], %[w]\n\t"
      "smlad %[a1], %[t], %[x02], %[a1]\n\t"
      "sxtb16 %[t], %[w], ror #8\n\t"
      "smlad %[a1], %[t], %[x13], %[a1]\n\t"
      "ldr %[w], [%[r2]], #4\n\t"
      "sxtb16 %[t], %[w]\n\t"
      "smlad %[a2], %[t], %[x02], %[a2]\n\t"
      "sxtb16 %[t], %[w], ror #8\n\t"
      "smlad %[a2], %[t], %[x13], %[a2]\n\t"
      "ldr %[w], [%[r3]], #4\n\t"
      "sxtb16 %[t], %[w]\n\t"
      "smlad %[a3], %[t], %[x02], %[a3]\n\t"
      "sxtb16 %[t], %[w], ror #8\n\t"
      "smlad %[a3], %[t], %[x13], %[a3]\n\t"
      "cmp %[x], %[end]\n\t"
      "bne 1b"
      : [a0] "+r"(a0), [a1] "+r"(a1), [a2] "+r"(a2), [a3] "+r"(a3), [x] "+r"(x), [r0] "+r"(r0), [r1] "+r"(r1),
        [r2] "+r"(r2), [r3] "+r"(r3), [x02] "=&r"(x02), [x13] "=&r"(x13), [w] "=&r"(w), [t] "=&r"(t)
      : [end] "r"(end)
      : "cc", "memory");
}
#endif

inline uint32_t word(const void* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// x as int16 in the order SXTB16 unpacks weights: each 4 values x0 x1 x2 x3 stored x0 x2 x1 x3.
// Returns the scale (x = q * scale); |q| is kept small enough that no int32 sum of n products with
// int8 weights can overflow.
float quantize(const float* x, size_t n, int16_t* q) {
  float peak = 0;
  for (size_t i = 0; i < n; ++i) peak = x[i] > peak ? x[i] : (-x[i] > peak ? -x[i] : peak);
  const int32_t limit = n * 128 > 65535 ? static_cast<int32_t>(2147483647 / (n * 128)) : 32767;
  if (peak == 0.0f) {
    std::memset(q, 0, n * sizeof(int16_t));
    return 0.0f;
  }
  const float inv = static_cast<float>(limit) / peak;
  static constexpr size_t kOrder[4] = {0, 2, 1, 3};
  for (size_t i = 0; i < n; ++i) {
    const float v = x[(i & ~size_t{3}) + kOrder[i & 3]] * inv;
    q[i] = static_cast<int16_t>(v + (v >= 0 ? 0.5f : -0.5f));
  }
  return peak / static_cast<float>(limit);
}

// out[o] += (sum_j w[o * stride + j] * x[j]) * row_scale[o] * x_scale for int8 w and quantized x,
// four rows a pass (the registers an M7 has for it); n_in a multiple of 4.
void dot_rows_q(const int8_t* w, size_t stride, const int16_t* x, size_t n_in, size_t n_out, const float* row_scale,
                float x_scale, float* out) {
  size_t o = 0;
  for (; o + 4 <= n_out; o += 4) {
    const int8_t *r0 = w + o * stride, *r1 = r0 + stride, *r2 = r1 + stride, *r3 = r2 + stride;
    int32_t a0 = 0, a1 = 0, a2 = 0, a3 = 0;
#if defined(__ARM_FEATURE_DSP)
    dot4_m7(r0, r1, r2, r3, x, x + n_in, a0, a1, a2, a3);
#else
    for (const int16_t *xp = x, *end = x + n_in; xp != end; xp += 4, r0 += 4, r1 += 4, r2 += 4, r3 += 4) {
      const uint32_t x02 = word(xp), x13 = word(xp + 2);
      const uint32_t w0 = word(r0), w1 = word(r1), w2 = word(r2), w3 = word(r3);
      a0 = smlad(sxtb16_odd(w0), x13, smlad(sxtb16(w0), x02, a0));
      a1 = smlad(sxtb16_odd(w1), x13, smlad(sxtb16(w1), x02, a1));
      a2 = smlad(sxtb16_odd(w2), x13, smlad(sxtb16(w2), x02, a2));
      a3 = smlad(sxtb16_odd(w3), x13, smlad(sxtb16(w3), x02, a3));
    }
#endif
    out[o] += static_cast<float>(a0) * row_scale[o] * x_scale;
    out[o + 1] += static_cast<float>(a1) * row_scale[o + 1] * x_scale;
    out[o + 2] += static_cast<float>(a2) * row_scale[o + 2] * x_scale;
    out[o + 3] += static_cast<float>(a3) * row_scale[o + 3] * x_scale;
  }
  for (; o < n_out; ++o) {
    const int8_t* r = w + o * stride;
    int32_t a = 0;
    for (size_t j = 0; j < n_in; j += 4) {
      const uint32_t w0 = word(r + j);
      a = smlad(sxtb16_odd(w0), word(x + j + 2), smlad(sxtb16(w0), word(x + j), a));
    }
    out[o] += static_cast<float>(a) * row_scale[o] * x_scale;
  }
}

// out = b + w . x for a row-major [n_out][n_in] w.
void linear(const float* w, const float* b, const float* x, size_t n_in, size_t n_out, float* out) {
  for (size_t o = 0; o < n_out; ++o) out[o] = b[o];
  dot_rows(w, n_in, x, n_in, n_out, out);
}

// G output channels of a 3x3 convolution over one input plane, accumulated into dst: the 3x3 window
// slides along each row (three loads a cell, not nine) and the G channels share it.
template <size_t G>
void conv3x3_acc(const float* w, size_t c_in, const float* src, size_t rows, size_t cols, size_t plane, float* dst) {
  float k[G][9];
  for (size_t g = 0; g < G; ++g)
    for (size_t t = 0; t < 9; ++t) k[g][t] = w[g * c_in * 9 + t];
  const size_t pc = cols + 2;
  for (size_t y = 1; y <= rows; ++y) {
    const float *up = src + (y - 1) * pc, *mid = up + pc, *down = mid + pc;
    float u0 = up[0], u1 = up[1], m0 = mid[0], m1 = mid[1], d0 = down[0], d1 = down[1];
    for (size_t x = 1; x <= cols; ++x) {
      const float u2 = up[x + 1], m2 = mid[x + 1], d2 = down[x + 1];
      for (size_t g = 0; g < G; ++g) {
        const float* q = k[g];
        dst[g * plane + y * pc + x] +=
            q[0] * u0 + q[1] * u1 + q[2] * u2 + q[3] * m0 + q[4] * m1 + q[5] * m2 + q[6] * d0 + q[7] * d1 + q[8] * d2;
      }
      u0 = u1, u1 = u2, m0 = m1, m1 = m2, d0 = d1, d1 = d2;
    }
  }
}

// 3x3 convolution and ReLU on maps stored with a one-cell zero border ([c][rows + 2][cols + 2]), so
// no tap needs a bounds check: out interior = relu(b + sum w * in) (+ residual's interior when given,
// the encoder's x + relu(conv(x))); out's border is left as it is.
void conv3x3_relu(const float* w, const float* b, const float* in, size_t c_in, size_t c_out, size_t rows, size_t cols,
                  const float* residual, float* out) {
  const size_t pc = cols + 2, plane = (rows + 2) * pc;
  for (size_t o = 0; o < c_out; ++o)
    for (size_t y = 1; y <= rows; ++y)
      for (size_t x = 1; x <= cols; ++x) out[o * plane + y * pc + x] = b[o];
  size_t o = 0;
  for (; o + 2 <= c_out; o += 2)
    for (size_t i = 0; i < c_in; ++i)
      conv3x3_acc<2>(w + (o * c_in + i) * 9, c_in, in + i * plane, rows, cols, plane, out + o * plane);
  for (; o < c_out; ++o)
    for (size_t i = 0; i < c_in; ++i)
      conv3x3_acc<1>(w + (o * c_in + i) * 9, c_in, in + i * plane, rows, cols, plane, out + o * plane);
  for (size_t i = 0; i < c_out * plane; ++i) {  // borders: relu(0) (+ 0)
    out[i] = relu(out[i]) + (residual ? residual[i] : 0.0f);
  }
}

size_t halves(size_t int16s) { return (int16s + 1) / 2; }  // floats of arena an int16 array takes

}  // namespace

size_t arena_floats(const Shape& s) {
  const size_t padded = s.padded_cells(), cc = s.tcn_channels;
  size_t total = 2 * s.inputs() + padded + 2 * size_t{s.conv_channels} * padded + s.proj_inputs() + 2 * cc;
  if (s.int8()) total += halves(s.proj_inputs());
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b);
    total += s.int8() ? halves(entries * cc) + entries : entries * cc;
  }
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
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b);
    if (s.int8()) {
      ring_q_[b] = reinterpret_cast<int16_t*>(take(halves(entries * s.tcn_channels)));
      ring_scale_[b] = take(entries);
    } else {
      ring_[b] = take(entries * s.tcn_channels);
    }
  }
  if (s.int8()) features_q_ = reinterpret_cast<int16_t*>(take(halves(s.proj_inputs())));
  const size_t padded = s.padded_cells();
  map_ = take(padded);
  a_ = take(size_t{s.conv_channels} * padded);
  b_ = take(size_t{s.conv_channels} * padded);
  features_ = take(s.proj_inputs());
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
  conv3x3_relu(w.conv_w[0], w.conv_b[0], map_, 1, c, rows, cols, nullptr, a_);
  conv3x3_relu(w.conv_w[1], w.conv_b[1], a_, c, c, rows, cols, a_, b_);
  conv3x3_relu(w.conv_w[2], w.conv_b[2], b_, c, c, rows, cols, b_, a_);
  for (size_t i = 0; i < c; ++i)  // the interior, in the projection's (channel, row, col) order
    for (size_t y = 0; y < rows; ++y)
      std::memcpy(features_ + (i * rows + y) * cols, a_ + i * plane + (y + 1) * pc + 1, cols * sizeof(float));
  if (s.int8()) {
    for (size_t o = 0; o < cc; ++o) h_[o] = w.proj_b[o];
    const float scale = quantize(features_, c * cells, features_q_);
    dot_rows_q(w.proj_q, c * cells, features_q_, c * cells, cc, w.proj_scale, scale, h_);
  } else {
    linear(w.proj_w, w.proj_b, features_, c * cells, cc, h_);
  }

  // causal dilated blocks: h + relu(taps . [h(t - (k-1)d), ..., h(t - d), h(t)])
  for (size_t b = 0; b < s.n_dilations; ++b) {
    const size_t entries = s.ring_entries(b), d = s.dilations[b];
    const float* bias = w.taps_b[b];
    for (size_t o = 0; o < cc; ++o) y_[o] = bias[o];
    if (s.int8()) {
      int16_t* ring = ring_q_[b];
      ring_scale_[b][head_[b]] = quantize(h_, cc, ring + head_[b] * cc);
      for (size_t t = 0; t < s.kernel; ++t) {
        const size_t at = (head_[b] + entries - (s.kernel - 1 - t) * d) % entries;
        dot_rows_q(w.taps_q[b] + t * cc, size_t{s.kernel} * cc, ring + at * cc, cc, cc, w.taps_scale[b],
                   ring_scale_[b][at], y_);
      }
    } else {
      float* ring = ring_[b];
      std::memcpy(ring + head_[b] * cc, h_, cc * sizeof(float));
      for (size_t t = 0; t < s.kernel; ++t) {
        const size_t at = (head_[b] + entries - (s.kernel - 1 - t) * d) % entries;
        dot_rows(w.taps_w[b] + t * cc, size_t{s.kernel} * cc, ring + at * cc, cc, cc, y_);
      }
    }
    for (size_t o = 0; o < cc; ++o) h_[o] += relu(y_[o]);
    head_[b] = static_cast<uint16_t>((head_[b] + 1) % entries);
  }
  linear(w.head_w, w.head_b, h_, cc, s.outputs, angles);
}

}  // namespace tf::model
