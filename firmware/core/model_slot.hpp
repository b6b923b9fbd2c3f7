// The band's model: a blob compiled into flash or uploaded into RAM the port sets aside
// (MODEL_BEGIN, MODEL_CHUNK in order, MODEL_COMMIT), checked against the board, then stepped once
// per streamed frame on the calibrated counts.
#pragma once
#include <cstddef>
#include <cstdint>

#include "board.hpp"
#include "tcn_step.hpp"
#include "wire.hpp"

namespace tf {

// The step's arena a band sets aside, in floats: 320 KB of the Teensy 4.1's fast DTCM, room for the
// shipped int8 model's matrices widened to int16. Every band port (and the emulator) attaches this much.
constexpr size_t kBandModelArenaFloats = 81920;

struct SlotResult {
  bool ok = true;
  wire::NakCode code{};
  uint32_t value = 0;  // ACK value when ok, NAK detail otherwise
  static SlotResult accept(uint32_t v) { return {true, {}, v}; }
  static SlotResult refuse(wire::NakCode c, uint32_t detail) { return {false, c, detail}; }
};

class ModelSlot {
 public:
  // Port memory: the upload area (capacity 0: this port takes no uploads) and the step's arena.
  void attach(uint8_t* area, size_t capacity, float* arena, size_t arena_len);
  // A blob in flash, used at boot and whenever no uploaded model is committed.
  SlotResult use_builtin(const uint8_t* blob, size_t len, const BoardConfig& board);

  SlotResult begin(uint32_t total_bytes);
  SlotResult chunk(uint32_t offset, const uint8_t* data, size_t len);
  SlotResult commit(const BoardConfig& board);

  bool ready() const { return stepper_.bound(); }
  uint32_t model_id() const { return ready() ? view_.shape.model_id : 0; }
  uint32_t rate_hz() const { return view_.shape.rate_mhz / 1000u; }
  size_t capacity() const { return capacity_; }
  uint8_t outputs() const { return view_.shape.outputs; }
  void reset() { stepper_.reset(); }
  // raw counts and the baseline's mean (nullptr: none) -> angles in hundredths of a degree.
  void step(const uint16_t* raw, const uint16_t* baseline_mean, int16_t* centideg);

 private:
  SlotResult bind(const uint8_t* blob, size_t len, const BoardConfig& board);

  uint8_t* area_ = nullptr;
  size_t capacity_ = 0;
  float* arena_ = nullptr;
  size_t arena_len_ = 0;
  const uint8_t* builtin_ = nullptr;
  size_t builtin_len_ = 0;
  uint32_t expected_ = 0, received_ = 0;
  model::ModelView view_;
  model::TcnStepper stepper_;
};

}  // namespace tf
