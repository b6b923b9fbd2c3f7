#include "model_slot.hpp"

#include <cstring>

namespace tf {

using wire::NakCode;

void ModelSlot::attach(uint8_t* area, size_t capacity, float* arena, size_t arena_len) {
  area_ = area;
  capacity_ = area ? capacity : 0;
  arena_ = arena;
  arena_len_ = arena_len;
}

SlotResult ModelSlot::bind(const uint8_t* blob, size_t len, const BoardConfig& board) {
  model::ModelView v;
  const auto err = model::parse_blob(blob, len, v);
  if (err != model::BlobError::kOk) return SlotResult::refuse(NakCode::kModelRejected, static_cast<uint32_t>(err));
  const auto& s = v.shape;
  if (s.rows != board.grid_rows || s.cols != board.grid_cols) {
    return SlotResult::refuse(NakCode::kModelMismatch, 1u << 24 | uint32_t{s.rows} << 8 | s.cols);
  }
  const uint32_t rate = s.rate_mhz / 1000u;
  if (s.rate_mhz % 1000u != 0 || rate < board.rate_min || rate > board.rate_max) {
    return SlotResult::refuse(NakCode::kModelMismatch, 2u << 24 | (rate & 0xFFFFFFu));
  }
  if (model::arena_floats(s) > arena_len_) {
    return SlotResult::refuse(NakCode::kModelMismatch, 3u << 24 | static_cast<uint32_t>(model::arena_floats(s)));
  }
  view_ = v;
  stepper_.bind(view_, arena_, arena_len_);
  return SlotResult::accept(s.model_id);
}

SlotResult ModelSlot::use_builtin(const uint8_t* blob, size_t len, const BoardConfig& board) {
  const SlotResult r = bind(blob, len, board);
  if (r.ok) {
    builtin_ = blob;
    builtin_len_ = len;
  }
  return r;
}

SlotResult ModelSlot::begin(uint32_t total_bytes) {
  if (total_bytes > capacity_) return SlotResult::refuse(NakCode::kModelTooLarge, static_cast<uint32_t>(capacity_));
  if (total_bytes < model::kHeaderBytes + 4) return SlotResult::refuse(NakCode::kOutOfRange, model::kHeaderBytes + 4);
  if (ready() && view_.w.in_scale == reinterpret_cast<const float*>(area_ + model::kHeaderBytes)) {
    stepper_ = model::TcnStepper{};  // the uploaded model's bytes are about to be overwritten
  }                                  // a model in flash keeps running until the commit
  expected_ = total_bytes;
  received_ = 0;
  return SlotResult::accept(static_cast<uint32_t>(capacity_));
}

SlotResult ModelSlot::chunk(uint32_t offset, const uint8_t* data, size_t len) {
  if (expected_ == 0) return SlotResult::refuse(NakCode::kOutOfRange, 0);  // no MODEL_BEGIN
  if (offset != received_ || len > expected_ - received_) return SlotResult::refuse(NakCode::kOutOfRange, received_);
  std::memcpy(area_ + offset, data, len);
  received_ += static_cast<uint32_t>(len);
  return SlotResult::accept(received_);
}

SlotResult ModelSlot::commit(const BoardConfig& board) {
  if (expected_ == 0 || received_ != expected_) return SlotResult::refuse(NakCode::kOutOfRange, received_);
  expected_ = 0;
  stepper_ = model::TcnStepper{};
  const SlotResult r = bind(area_, received_, board);
  if (!r.ok && builtin_) bind(builtin_, builtin_len_, board);  // a refused upload leaves the flash model
  return r;
}

void ModelSlot::step(const uint16_t* raw, const uint16_t* baseline_mean, int16_t* centideg) {
  float counts[model::kMaxInputs];
  float angles[model::kMaxOutputs];
  const size_t n = view_.shape.inputs();
  for (size_t i = 0; i < n; ++i) {
    counts[i] = static_cast<float>(raw[i]) - (baseline_mean ? static_cast<float>(baseline_mean[i]) : 0.0f);
  }
  stepper_.step(counts, angles);
  for (size_t i = 0; i < view_.shape.outputs; ++i) {
    const float c = angles[i] * 100.0f;
    const float clamped = c > 32767.0f ? 32767.0f : (c < -32768.0f ? -32768.0f : c);
    centideg[i] = static_cast<int16_t>(clamped + (clamped >= 0 ? 0.5f : -0.5f));
  }
}

}  // namespace tf
