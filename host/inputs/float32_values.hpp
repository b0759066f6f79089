// float32 jobs in the host: inputs checked against float32's range with the spec's own field
// names (before the job runs), and the CPU reference's doubles rounded to float32 when the
// user asks for f32 results from it, so that --precision is honoured on every backend.
#pragma once

#include <span>
#include <vector>

#include "inputs/job.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// Throws InputError ("spec.json: curves[0].points[1][0]: 1e+39 does not fit float32 ...;
// use --precision f64") when an input coordinate is beyond float32's range.
void check_float32_inputs(const Job& job);

// Rounds every coordinate to the nearest float32 (held in a double).
void round_to_float32(std::span<double> values);
void round_to_float32(JobResult& result);

// A sink that rounds the coordinates to float32 before it passes them on.
class Float32Rounding : public ResultSink {
 public:
  explicit Float32Rounding(ResultSink& next) : next_(next) {}
  void begin(const ResultLayout& layout) override { next_.begin(layout); }
  void write(std::span<const double> coords) override;
  void chunk_done(std::uint64_t done, std::uint64_t total) override {
    next_.chunk_done(done, total);
  }

 private:
  ResultSink& next_;
  std::vector<double> rounded_;
};

}  // namespace subdiv::host
