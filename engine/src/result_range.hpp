// Values that leave their precision's range: inputs that float32 cannot hold, and results that
// overflow on the way. Found before a job runs (inputs) or as its results come back (every level
// returned, every streamed chunk), so that no job ever hands out inf or NaN as a result.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"
#include "subdiv/stream.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

// The largest |value| a number of `precision` holds.
double largest_value(Precision precision);

// The index of the first value that is not finite or above `largest` in magnitude; npos if none.
std::size_t first_out_of_range(std::span<const double> values, double largest);

// Throws InputError when an input coordinate does not fit `precision` ("curves[3]: point 7 ...").
void check_input_range(const CurveBatch& curves, Precision precision);
void check_input_range(const PieceBatch& pieces, Precision precision);

// For an error: the first level (1..levels) at which the values of one curve (or root piece)
// leave the range, found by refining it alone on the reference; -1 when that would take long.
using FirstLevel = std::function<int(std::size_t)>;

// Throws InputError naming the curve (or root piece) and the level when a returned level holds
// a value out of range. `level` is that batch's level; `first_level` may be empty.
void check_result_range(const CurveBatch& level_batch, int level, Precision precision,
                        const FirstLevel& first_level);
void check_result_range(const PieceBatch& level_batch, int level, std::uint64_t pieces_per_root,
                        Precision precision, const FirstLevel& first_level);

// The FirstLevel of a job's curves (or root pieces), found on the CPU reference; it keeps
// references to the scheme and the batch.
FirstLevel first_overflow_level(const MaskScheme& scheme, const CurveBatch& curves, int levels,
                                Precision precision);
FirstLevel first_overflow_level(const IfsScheme& scheme, const PieceBatch& pieces, int levels,
                                Precision precision);

// Every level a job returns, checked (the first is the input when all_levels is set).
void check_levels(const CurveResult& result, const MaskScheme& scheme, const CurveBatch& curves,
                  const RefineOptions& options);
void check_levels(const PieceResult& result, const IfsScheme& scheme, const PieceBatch& pieces,
                  const RefineOptions& options);

// A sink that checks every streamed coordinate before it passes it on.
class RangeCheckingSink : public ResultSink {
 public:
  RangeCheckingSink(ResultSink& next, int level, Precision precision, FirstLevel first_level)
      : next_(next), level_(level), precision_(precision), first_level_(std::move(first_level)) {}
  void begin(const ResultLayout& layout) override;
  void write(std::span<const double> coords) override;
  void chunk_done(std::uint64_t done, std::uint64_t total) override {
    next_.chunk_done(done, total);
  }

 private:
  ResultSink& next_;
  int level_;
  Precision precision_;
  FirstLevel first_level_;
  ResultLayout layout_;
  std::uint64_t values_seen_ = 0;  // coordinates written so far
};

}  // namespace subdiv
