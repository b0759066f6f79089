// A parsed job (scheme, levels, input batch), its size estimate, and running it on a Refiner.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "inputs/input_file.hpp"
#include "inputs/piece_kind.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv::host {

// The two scheme families: curves under a mask, or pieces (tuples of points) under an IFS.
enum class Family { Curves, Pieces };

struct Job {
  std::string label;  // the spec file as given, for messages
  Family family = Family::Curves;
  MaskScheme mask;                       // Family::Curves
  IfsScheme ifs;                         // Family::Pieces
  bool bezier = false;                   // the pieces are Bezier control polygons (drawn as curves)
  PieceKind piece = PieceKind::Polygon;  // what a piece is, for OBJ, PLY and SVG (spec "piece")
  int levels = 0;
  CurveBatch curves;
  PieceBatch pieces;
  // The files it reads: the spec first, then each points, batch or pieces file.
  std::vector<InputFile> inputs;
  // Per curve of an inline "curves" array, the field its points came from ("curves[2].points"
  // or "curves[2].points_file (star.csv)"); empty for a batch of .npy files.
  std::vector<std::string> curve_fields;

  int dim() const { return family == Family::Curves ? curves.dim : pieces.dim; }
  // The rounding growth per level of the scheme (for tolerances).
  double growth() const { return family == Family::Curves ? mask.growth() : ifs.growth(); }
  // The largest |coordinate| of the input.
  double max_abs_input() const;
  // "bspline degree 3", "sierpinski", ...
  const std::string& scheme_name() const { return family == Family::Curves ? mask.name : ifs.name; }
};

// How many points level `level` of the job holds, as a double (it may exceed 2^64).
double points_at_level(const Job& job, int level);

// What a job will hold in memory, estimated before anything is allocated.
struct SizeEstimate {
  double output_points = 0;  // points in the last level
  double bytes = 0;          // results returned to the host plus the working buffers
};
SizeEstimate estimate_size(const Job& job, Precision precision, Backend backend, bool all_levels);

// Throws CapacityError ("needs about X ..., over the memory limit of Y") when the estimate
// exceeds `limit`. `limit_source` says where the limit came from, for the message.
void check_size(const Job& job, Precision precision, Backend backend, bool all_levels,
                std::uint64_t limit, const std::string& limit_source);

// The result of one job: one batch per level returned.
struct JobResult {
  std::vector<CurveBatch> curves;  // Family::Curves
  std::vector<PieceBatch> pieces;  // Family::Pieces
  std::size_t level_count() const { return curves.empty() ? pieces.size() : curves.size(); }
};

// Runs the job on the refiner. Engine input errors get the spec's name in front.
JobResult run_job(Refiner& refiner, const Job& job, const RefineOptions& options);
// The job's last level as an indexed mesh (Refiner::refine_indexed; IFS jobs).
IndexedPieces indexed_job(Refiner& refiner, const Job& job, const RefineOptions& options);
// The job's plan (Refiner::summarize), with the same error messages.
JobSummary summarize_job(Refiner& refiner, const Job& job, const RefineOptions& options);
// Streams the job's last level into `sink` (Refiner::stream), with the same error messages.
StreamReport stream_job(Refiner& refiner, const Job& job, const RefineOptions& options,
                        ResultSink& sink);

}  // namespace subdiv::host
