// C ABI over the core's TCN step (a blob copied to aligned memory, its arena), for hil_sim and tests.
#include <cstring>
#include <new>

#include "../../core/tcn_step.hpp"

namespace {
struct NativeModel {
  uint8_t* blob = nullptr;  // a float array underneath: 4-byte aligned
  float* arena = nullptr;
  tf::model::ModelView view;
  tf::model::TcnStepper stepper;
  ~NativeModel() {
    delete[] reinterpret_cast<float*>(blob);
    delete[] arena;
  }
};
}  // namespace

extern "C" {

// Returns a handle, or null with *err set to the core's BlobError (or 100: out of memory).
// widen: an arena with room for an int8 blob's matrices widened to int16 (as the Teensy and the sim give).
void* tf_model_open(const uint8_t* data, size_t len, int widen, int* err) {
  auto* m = new (std::nothrow) NativeModel;
  float* words = m ? new (std::nothrow) float[len / sizeof(float) + 1] : nullptr;  // 4-byte aligned copy
  if (!words) {
    delete m;
    *err = 100;
    return nullptr;
  }
  m->blob = reinterpret_cast<uint8_t*>(words);
  std::memcpy(m->blob, data, len);
  const auto e = tf::model::parse_blob(m->blob, len, m->view);
  if (e != tf::model::BlobError::kOk) {
    delete m;
    *err = static_cast<int>(e);
    return nullptr;
  }
  const size_t need = widen ? tf::model::fast_arena_floats(m->view.shape) : tf::model::arena_floats(m->view.shape);
  m->arena = new (std::nothrow) float[need];
  if (!m->arena || !m->stepper.bind(m->view, m->arena, need)) {
    delete m;
    *err = 100;
    return nullptr;
  }
  *err = 0;
  return m;
}

void tf_model_close(void* h) { delete static_cast<NativeModel*>(h); }

void tf_model_reset(void* h) { static_cast<NativeModel*>(h)->stepper.reset(); }

// frames: n x inputs calibrated counts; angles: n x outputs degrees.
void tf_model_run(void* h, const float* frames, size_t n, float* angles) {
  auto& m = *static_cast<NativeModel*>(h);
  const auto& s = m.view.shape;
  for (size_t i = 0; i < n; ++i) m.stepper.step(frames + i * s.inputs(), angles + i * s.outputs);
}

uint32_t tf_model_id(void* h) { return static_cast<NativeModel*>(h)->view.shape.model_id; }

size_t tf_model_arena_floats(void* h) { return tf::model::arena_floats(static_cast<NativeModel*>(h)->view.shape); }

size_t tf_model_fast_arena_floats(void* h) {
  return tf::model::fast_arena_floats(static_cast<NativeModel*>(h)->view.shape);
}

int tf_model_widened(void* h) { return static_cast<NativeModel*>(h)->stepper.widened() ? 1 : 0; }

}  // extern "C"
