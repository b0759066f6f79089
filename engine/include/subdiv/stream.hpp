// Streamed jobs: the layout announced before the first point, the sink that takes the points in
// order, and the report of how the job was cut.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace subdiv {

// The shape of a job's last level, known before it runs: what a streamed job will deliver.
struct ResultLayout {
  int dim = 2;
  std::uint64_t points = 0;            // points of the last level (pieces x r for IFS)
  std::vector<std::uint64_t> offsets;  // curves: curve c is points offsets[c] .. offsets[c+1]-1
  int tuple_size = 0;                  // IFS: points per piece (0 for curves)
  std::uint64_t pieces = 0;            // IFS: pieces of the last level
  std::uint64_t roots = 0;             // IFS: root pieces (pieces / roots per root)
};

// Where a streamed job delivers its last level: begin() once with the layout, then write() with
// the coordinates (dim per point) of consecutive points, in order, in parts of whole points,
// until layout.points have come. write() runs on a thread of the job's own while the next chunk
// is refined; an exception it throws stops the job and is rethrown by Refiner::stream.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  virtual void begin(const ResultLayout& layout) = 0;
  virtual void write(std::span<const double> coords) = 0;
  // For progress reports: once with done = 0 right after begin(), then after the writes of
  // each chunk: `done` of `total` chunks.
  virtual void chunk_done(std::uint64_t done, std::uint64_t total) {
    static_cast<void>(done);
    static_cast<void>(total);
  }
};

// How a streamed job was cut (see JobSummary for the plan before it runs).
struct StreamReport {
  std::uint64_t chunks = 0;             // chunks refined one after another
  int split_level = 0;                  // levels refined whole before the chunks
  std::uint64_t peak_chunk_points = 0;  // the most output points one chunk computed
  double wall_ms = 0;                   // the whole job, from the first level to the last write
};

}  // namespace subdiv
