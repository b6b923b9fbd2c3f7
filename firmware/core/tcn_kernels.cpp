#include "tcn_kernels.hpp"

// The firmware's one hot loop: every port builds it at -O3 whatever its size setting.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif

#include <cmath>
#include <cstring>

namespace tf::model::kernels {
namespace {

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

}  // namespace

// eight rows at a time so each input is loaded once per eight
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

void linear(const float* w, const float* b, const float* x, size_t n_in, size_t n_out, float* out) {
  for (size_t o = 0; o < n_out; ++o) out[o] = b[o];
  dot_rows(w, n_in, x, n_in, n_out, out);
}

float conv3x3_relu(const float* w, const float* b, const float* in, size_t c_in, size_t c_out, size_t rows, size_t cols,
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
  float peak = 0;
  if (residual) {
    for (size_t i = 0; i < c_out * plane; ++i) peak = std::fmax(peak, std::fabs(out[i] = relu(out[i]) + residual[i]));
  } else {
    for (size_t i = 0; i < c_out * plane; ++i) peak = std::fmax(peak, out[i] = relu(out[i]));
  }
  return peak;
}

}  // namespace tf::model::kernels
