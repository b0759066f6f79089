// Writing a result as it streams in: a ResultSink per file format that writes the points into
// an output's files as they come, in order, holding none of them (.npy, PLY, raw, CSV). SVG and
// OBJ need the whole result (bounds first, welded vertices) and are written from it instead.
#pragma once

#include <memory>

#include "inputs/job.hpp"
#include "outputs/output_format.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// A sink that writes into files; finish() completes them (then the caller commits them).
class ResultWriter : public ResultSink {
 public:
  virtual void finish() = 0;
};

// Whether a format can be written as the result streams in (not SVG or OBJ).
bool streams(Format format);

// The writer of `format` for the job's output files; std::logic_error for SVG and OBJ.
std::unique_ptr<ResultWriter> make_result_writer(const OutputFiles& files, Format format,
                                                 const Job& job, const NumberSettings& numbers);

// The layout of a whole level of the job, as a stream of it would announce it.
ResultLayout layout_of(const CurveJob& job, const CurveBatch& level);
ResultLayout layout_of(const PieceJob& job, const PieceBatch& level);

}  // namespace subdiv::host
