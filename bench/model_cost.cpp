// Runs N steps of the core's TCN on a model blob; `make bench` runs it under callgrind twice (N and 0)
// and reports the instruction difference per step beside the Cortex-M7 count from QEMU.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "../firmware/core/tcn_step.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: model_cost MODEL.fmgm STEPS\n");
    return 2;
  }
  std::FILE* f = std::fopen(argv[1], "rb");
  if (!f) return 2;
  std::vector<float> words(4u << 20);  // 16 MB, 4-byte aligned
  const size_t len = std::fread(words.data(), 1, words.size() * sizeof(float), f);
  std::fclose(f);
  tf::model::ModelView view;
  if (tf::model::parse_blob(reinterpret_cast<const uint8_t*>(words.data()), len, view) != tf::model::BlobError::kOk) {
    return 3;
  }
  std::vector<float> arena(tf::model::arena_floats(view.shape));
  tf::model::TcnStepper step;
  if (!step.bind(view, arena.data(), arena.size())) return 4;
  const long n = std::atol(argv[2]);
  std::vector<float> counts(view.shape.inputs()), angles(view.shape.outputs);
  float sink = 0;
  for (long i = 0; i < n; ++i) {
    for (size_t c = 0; c < counts.size(); ++c)
      counts[c] = static_cast<float>((i * 7 + static_cast<long>(c) * 13) % 900);
    step.step(counts.data(), angles.data());
    sink += angles[0];
  }
  std::printf("%g\n", static_cast<double>(sink));
  return 0;
}
