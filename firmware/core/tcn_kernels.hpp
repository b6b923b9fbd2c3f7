// The TCN step's inner loops (tcn_kernels.cpp: float; tcn_kernels_int.cpp: the integer ones of int8
// blobs, Cortex-M4/M7 SMLAD where the core is built for one and the same integers elsewhere).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "model_blob.hpp"

namespace tf::model::kernels {

inline float relu(float v) { return std::fmax(v, 0.0f); }  // VMAXNM on an FPv5 M7

// out[o] += sum_j w[o * stride + j] * x[j] for o < n_out (float).
void dot_rows(const float* w, size_t stride, const float* x, size_t n_in, size_t n_out, float* out);

// out = b + w . x for a row-major [n_out][n_in] w.
void linear(const float* w, const float* b, const float* x, size_t n_in, size_t n_out, float* out);

// 3x3 convolution and ReLU on maps stored with a one-cell zero border ([c][rows + 2][cols + 2]):
// out interior = relu(b + sum w * in) (+ residual), out's border = relu(0) (+ residual's border).
// Returns the largest |out|.
float conv3x3_relu(const float* w, const float* b, const float* in, size_t c_in, size_t c_out, size_t rows, size_t cols,
                   const float* residual, float* out);

// out[o] += row_scale[o] * sum_t x_scale[t] * (sum_j w[o * stride + t * n + j] * x[t][j]): a row's
// taps lie one after another, each against its own int16 vector; each tap's sum exact in int32. n a
// multiple of 4; every x[t] and row of w 4-byte aligned. int8 rows are unpacked in SXTB16's order, so
// x must be in pair order (each 4 values x0 x1 x2 x3 stored x0 x2 x1 x3, see `pair_order`); int16
// rows pair with x word by word.
void dot_taps_i8(const int8_t* w, size_t stride, const int16_t* const* x, const float* x_scale, size_t taps, size_t n,
                 size_t n_out, const float* row_scale, float* out);
void dot_taps_i16(const int16_t* w, size_t stride, const int16_t* const* x, const float* x_scale, size_t taps, size_t n,
                  size_t n_out, const float* row_scale, float* out);

// Where value i of a vector goes in pair order.
inline size_t pair_order(size_t i) {
  static constexpr size_t kOrder[4] = {0, 2, 1, 3};
  return (i & ~size_t{3}) + kOrder[i & 3];
}

// An int8 row widened to int16 in pair order, so dot_taps_i16 gives dot_taps_i8's integers.
void widen_row(const int8_t* w, size_t n, int16_t* out);

// The largest |q| for a vector of n terms against weights up to w_peak, such that no int32 sum
// of their products can overflow (and at most 32767).
int32_t quantize_limit(size_t n, int32_t w_peak);

// [c][c][3][3] float weights to [c][3][3][c4] int16 (spare channels zero), w_peak a channel (scale[o]).
void quantize_conv_weights(const float* w, size_t c, size_t c4, int32_t w_peak, int16_t* q, float* scale);

// x quantized to int16 in pair order: x = q * scale (the returned scale), |q| <= limit.
float quantize_pairs(const float* x, size_t n, int32_t limit, int16_t* q);

// The planes' interiors ([c][rows + 2][cols + 2] float, largest |value| peak) quantized into a
// channels-last map ([rows + 2][cols + 2][c4] int16, c4 >= c a multiple of 4) whose border and spare
// channels stay as they are (zero); returns the scale, |q| <= limit.
float quantize_channels_last(const float* planes, float peak, size_t c, size_t rows, size_t cols, size_t c4,
                             int32_t limit, int16_t* q);

// The 3x3 convolution of int8 blobs in integers: xq a channels-last map as above, wq [c_out][3][3][c4]
// int16 with a scale per output channel, c_out <= kMaxConvChannels. out interior = relu(b + acc *
// w_scale[o] * x_scale) + residual's interior; out's border is left as it is. Returns the largest |out|
// of the interior.
float conv3x3_relu_i16(const int16_t* wq, const float* w_scale, const float* b, const int16_t* xq, float x_scale,
                       size_t c4, size_t c_out, size_t rows, size_t cols, const float* residual, float* out);

}  // namespace tf::model::kernels
