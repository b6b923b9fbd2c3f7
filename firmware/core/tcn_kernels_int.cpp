// The integer half of the kernels (int8 blobs): SXTB16/SMLAD dot products, widening, quantization and
// the int16 convolution.
#include "tcn_kernels.hpp"

// The firmware's one hot loop: every port builds it at -O3 whatever its size setting.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("O3")
#endif

#include <cmath>
#include <cstring>

#if defined(__ARM_FEATURE_DSP)
#include <arm_acle.h>
#endif

namespace tf::model::kernels {
namespace {

// fmax, fabs and round are one instruction each on an FPv5 M7 (VMAXNM, VABS, VRINTA) and exact everywhere
float peak_of(const float* x, size_t n) {
  float peak = 0;
  for (size_t i = 0; i < n; ++i) peak = std::fmax(peak, std::fabs(x[i]));
  return peak;
}
int16_t to_q(float v) { return static_cast<int16_t>(static_cast<int32_t>(std::round(v))); }

inline uint32_t word(const void* p) {
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// SXTB16 and SMLAD (Cortex-M4/M7 DSP), in portable C++ elsewhere: the results are integers, so
// every port computes the same bits.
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
// The rows advance past what they read.
inline void dot4(const int8_t*& r0, const int8_t*& r1, const int8_t*& r2, const int8_t*& r3, const int16_t* x,
                 const int16_t* end, int32_t* acc) {
  int32_t a0 = acc[0], a1 = acc[1], a2 = acc[2], a3 = acc[3];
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
  acc[0] = a0, acc[1] = a1, acc[2] = a2, acc[3] = a3;
}

// Four int16 rows against one int16 vector, 4 inputs a step: one LDRD for x, one per row, two SMLAD
// per row (13 instructions for 16 multiply-adds, against 21 from int8 rows), two steps a loop pass.
// The rows advance past what they read.
#define TF_DOT4_I16_STEP                   \
  "ldrd %[x01], %[x23], [%[x]], #8\n\t"    \
  "ldrd %[w01], %[w23], [%[r0]], #8\n\t"   \
  "smlad %[a0], %[w01], %[x01], %[a0]\n\t" \
  "smlad %[a0], %[w23], %[x23], %[a0]\n\t" \
  "ldrd %[w01], %[w23], [%[r1]], #8\n\t"   \
  "smlad %[a1], %[w01], %[x01], %[a1]\n\t" \
  "smlad %[a1], %[w23], %[x23], %[a1]\n\t" \
  "ldrd %[w01], %[w23], [%[r2]], #8\n\t"   \
  "smlad %[a2], %[w01], %[x01], %[a2]\n\t" \
  "smlad %[a2], %[w23], %[x23], %[a2]\n\t" \
  "ldrd %[w01], %[w23], [%[r3]], #8\n\t"   \
  "smlad %[a3], %[w01], %[x01], %[a3]\n\t" \
  "smlad %[a3], %[w23], %[x23], %[a3]\n\t"
#define TF_DOT4_I16_OPERANDS                                                                               \
  : [a0] "+r"(a0), [a1] "+r"(a1), [a2] "+r"(a2), [a3] "+r"(a3), [x] "+r"(x), [r0] "+r"(r0), [r1] "+r"(r1),     \
    [r2] "+r"(r2), [r3] "+r"(r3), [x01] "=&r"(x01), [x23] "=&r"(x23), [w01] "=&r"(w01), [w23] "=&r"(w23)      \
  : [end] "r"(end)                                                                                              \
  : "cc", "memory"
inline void dot4(const int16_t*& r0, const int16_t*& r1, const int16_t*& r2, const int16_t*& r3, const int16_t* x,
                 const int16_t* end, int32_t* acc) {
  int32_t a0 = acc[0], a1 = acc[1], a2 = acc[2], a3 = acc[3];
  uint32_t x01, x23, w01, w23;
  // an odd number of steps (bit 3 of the byte count): one before the loop
  __asm__ volatile("sub %[w01], %[end], %[x]\n\ttst %[w01], #8\n\tbeq 2f\n\t" TF_DOT4_I16_STEP
                   "2:\n\tcmp %[x], %[end]\n\tbeq 3f\n"
                   "1:\n\t" TF_DOT4_I16_STEP TF_DOT4_I16_STEP "cmp %[x], %[end]\n\tbne 1b\n3:" TF_DOT4_I16_OPERANDS);
  acc[0] = a0, acc[1] = a1, acc[2] = a2, acc[3] = a3;
}
#undef TF_DOT4_I16_STEP
#undef TF_DOT4_I16_OPERANDS
#endif

// One row: acc + sum_j r[j] * x[j], int8 rows in pair order as above.
int32_t dot1(const int8_t* r, const int16_t* x, size_t n, int32_t a) {
  for (size_t j = 0; j < n; j += 4) {
    const uint32_t w = word(r + j);
    a = smlad(sxtb16_odd(w), word(x + j + 2), smlad(sxtb16(w), word(x + j), a));
  }
  return a;
}

int32_t dot1(const int16_t* r, const int16_t* x, size_t n, int32_t a) {
  for (size_t j = 0; j < n; j += 2) a = smlad(word(r + j), word(x + j), a);
  return a;
}

#if !defined(__ARM_FEATURE_DSP)
// the portable four-row pass: the same integers as the M7's
template <typename W>
void dot4(const W*& r0, const W*& r1, const W*& r2, const W*& r3, const int16_t* x, const int16_t* end, int32_t* acc) {
  const size_t n = static_cast<size_t>(end - x);
  acc[0] = dot1(r0, x, n, acc[0]), acc[1] = dot1(r1, x, n, acc[1]);
  acc[2] = dot1(r2, x, n, acc[2]), acc[3] = dot1(r3, x, n, acc[3]);
  r0 += n, r1 += n, r2 += n, r3 += n;
}
#endif

// dot_taps for int8 or int16 rows: four rows a pass, the taps of a row read in one sweep.
template <typename W>
void dot_taps(const W* w, size_t stride, const int16_t* const* x, const float* x_scale, size_t taps, size_t n,
              size_t n_out, const float* row_scale, float* out) {
  size_t o = 0;
  if (n > 0) {
    for (; o + 4 <= n_out; o += 4) {
      const W *r0 = w + o * stride, *r1 = r0 + stride, *r2 = r1 + stride, *r3 = r2 + stride;
      float f[4] = {};
      for (size_t t = 0; t < taps; ++t) {
        int32_t a[4] = {};
        dot4(r0, r1, r2, r3, x[t], x[t] + n, a);
        for (size_t k = 0; k < 4; ++k) f[k] += static_cast<float>(a[k]) * x_scale[t];
      }
      for (size_t k = 0; k < 4; ++k) out[o + k] += f[k] * row_scale[o + k];
    }
  }
  for (; o < n_out; ++o) {
    float f = 0;
    for (size_t t = 0; t < taps; ++t) f += static_cast<float>(dot1(w + o * stride + t * n, x[t], n, 0)) * x_scale[t];
    out[o] += f * row_scale[o];
  }
}

}  // namespace

void dot_taps_i8(const int8_t* w, size_t stride, const int16_t* const* x, const float* x_scale, size_t taps, size_t n,
                 size_t n_out, const float* row_scale, float* out) {
  dot_taps(w, stride, x, x_scale, taps, n, n_out, row_scale, out);
}

void dot_taps_i16(const int16_t* w, size_t stride, const int16_t* const* x, const float* x_scale, size_t taps, size_t n,
                  size_t n_out, const float* row_scale, float* out) {
  dot_taps(w, stride, x, x_scale, taps, n, n_out, row_scale, out);
}

void widen_row(const int8_t* w, size_t n, int16_t* out) {
  for (size_t i = 0; i < n; ++i) out[pair_order(i)] = w[i];
}

int32_t quantize_limit(size_t n, int32_t w_peak) {
  const uint64_t terms = uint64_t{n} * static_cast<uint64_t>(w_peak > 0 ? w_peak : 1);
  const uint64_t limit = terms ? 2147483647u / terms : 32767u;
  return limit > 32767u ? 32767 : static_cast<int32_t>(limit);
}

void quantize_conv_weights(const float* w, size_t c, size_t c4, int32_t w_peak, int16_t* q, float* scale) {
  const size_t taps = c * 9;
  std::memset(q, 0, c * 9 * c4 * sizeof(int16_t));
  for (size_t o = 0; o < c; ++o) {
    const float* wo = w + o * taps;
    const float peak = peak_of(wo, taps);
    scale[o] = peak / static_cast<float>(w_peak);
    const float inv = peak > 0.0f ? static_cast<float>(w_peak) / peak : 0.0f;
    for (size_t i = 0; i < c; ++i)
      for (size_t t = 0; t < 9; ++t) q[(o * 9 + t) * c4 + i] = to_q(wo[i * 9 + t] * inv);
  }
}

float quantize_pairs(const float* x, size_t n, int32_t limit, int16_t* q) {
  const float peak = peak_of(x, n);
  const float inv = peak > 0.0f ? static_cast<float>(limit) / peak : 0.0f;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    q[i] = to_q(x[i] * inv), q[i + 1] = to_q(x[i + 2] * inv);
    q[i + 2] = to_q(x[i + 1] * inv), q[i + 3] = to_q(x[i + 3] * inv);
  }
  for (; i < n; ++i) q[i] = to_q(x[pair_order(i)] * inv);
  return peak > 0.0f ? peak / static_cast<float>(limit) : 0.0f;
}

float quantize_channels_last(const float* planes, float peak, size_t c, size_t rows, size_t cols, size_t c4,
                             int32_t limit, int16_t* q) {
  const size_t pc = cols + 2, plane = (rows + 2) * pc;
  const float inv = peak > 0.0f ? static_cast<float>(limit) / peak : 0.0f;
  for (size_t i = 0; i < c; ++i) {
    const float* src = planes + i * plane;
    int16_t* dst = q + i;
    for (size_t y = 1; y <= rows; ++y)
      for (size_t x = y * pc + 1, end = x + cols; x < end; ++x) dst[x * c4] = to_q(src[x] * inv);
  }
  return peak > 0.0f ? peak / static_cast<float>(limit) : 0.0f;
}

float conv3x3_relu_i16(const int16_t* wq, const float* w_scale, const float* b, const int16_t* xq, float x_scale,
                       size_t c4, size_t c_out, size_t rows, size_t cols, const float* residual, float* out) {
  const size_t pc = cols + 2, plane = (rows + 2) * pc, span = 3 * c4;  // span: one row of the window
  const size_t stride = 3 * span, row_step = pc * c4;
  float scale[kMaxConvChannels], peak = 0;
  int32_t acc[kMaxConvChannels];
  for (size_t o = 0; o < c_out; ++o) scale[o] = w_scale[o] * x_scale;
  for (size_t y = 1; y <= rows; ++y)
    for (size_t x = 1; x <= cols; ++x) {
      const int16_t* window = xq + ((y - 1) * pc + x - 1) * c4;
      size_t o = 0;
#if defined(__ARM_FEATURE_DSP)
      for (; o + 4 <= c_out; o += 4) {
        const int16_t *r0 = wq + o * stride, *r1 = r0 + stride, *r2 = r1 + stride, *r3 = r2 + stride;
        int32_t a[4] = {};
        for (size_t ky = 0; ky < 3; ++ky) {
          const int16_t* row = window + ky * row_step;
          dot4(r0, r1, r2, r3, row, row + span, a);
        }
        for (size_t k = 0; k < 4; ++k) acc[o + k] = a[k];
      }
#endif
      for (; o < c_out; ++o) {
        int32_t a = 0;
        for (size_t ky = 0; ky < 3; ++ky) a = dot1(wq + o * stride + ky * span, window + ky * row_step, span, a);
        acc[o] = a;
      }
      const size_t cell = y * pc + x;
      for (o = 0; o < c_out; ++o) {
        const float v = relu(b[o] + static_cast<float>(acc[o]) * scale[o]);
        peak = std::fmax(peak, std::fabs(out[o * plane + cell] = residual ? v + residual[o * plane + cell] : v));
      }
    }
  return peak;
}

}  // namespace tf::model::kernels
