// One frame in, joint angles out: the streaming step of the TCN a model blob describes (the same
// maths as the host's NAME.step.onnx). No heap: state and scratch live in a caller-owned arena.
#pragma once
#include <cstddef>
#include <cstdint>

#include "model_blob.hpp"

namespace tf::model {

// Floats of arena a model needs: its input normalisation (a RAM copy, so adaptation can rewrite
// it), one ring of past features per dilated block (int16 with a scale each in int8 blobs), the
// per-frame maps, and for int8 blobs the int16 weights and map of the encoder's integer convolutions.
size_t arena_floats(const Shape& s);
// With room for this many, an int8 blob's projection and taps are also widened to int16 at bind (two
// bytes a weight, in fast RAM on the band): the same integers, about a quarter fewer instructions a
// step (the shipped model on the M7: 270,715 against 351,323).
size_t fast_arena_floats(const Shape& s);

class TcnStepper {
 public:
  // False (and unbound) if the arena is too small for the model (arena_floats).
  bool bind(const ModelView& model, float* arena, size_t arena_len);
  bool bound() const { return model_ != nullptr; }
  const Shape& shape() const { return model_->shape; }
  void reset();  // zero history, as after power-up: the first receptive field of frames warms up

  // counts: shape().inputs() calibrated counts (raw - baseline) in the model's channel order;
  // angles: shape().outputs values in degrees.
  void step(const float* counts, float* angles);

  // The input normalisation in use: map = count * scale + offset (the blob's until rewritten).
  float* in_scale() { return scale_; }
  float* in_offset() { return offset_; }
  bool widened() const { return proj16_ != nullptr; }  // bound with fast_arena_floats of arena

 private:
  void encode();
  void dot_q(const int8_t* w8, const int16_t* w16, size_t stride, const int16_t* const* x, const float* x_scale,
             size_t taps, size_t n, const float* row_scale, float* out);

  const ModelView* model_ = nullptr;
  float *scale_ = nullptr, *offset_ = nullptr;
  float* ring_[kMaxDilations] = {};      // float32 blobs: past features
  int16_t* ring_q_[kMaxDilations] = {};  // int8 blobs: past features quantized, with their scales
  float* ring_scale_[kMaxDilations] = {};
  int16_t* features_q_ = nullptr;
  int16_t* map_q_ = nullptr;  // int8 blobs: the encoder's map, channels last, for the integer convs
  int16_t* conv_q_[2] = {};
  float* conv_scale_[2] = {};
  int16_t* proj16_ = nullptr;  // widened int8 matrices (nullptr: read in place)
  int16_t* taps16_[kMaxDilations] = {};
  uint16_t head_[kMaxDilations] = {};
  float *map_ = nullptr, *a_ = nullptr, *b_ = nullptr, *features_ = nullptr, *h_ = nullptr, *y_ = nullptr;
};

}  // namespace tf::model
