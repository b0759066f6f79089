// A parsed job (scheme, levels, input batch), its size estimate, and running it on a Refiner.
// A job holds one family job type (CurveJob, PieceJob) in a variant; code that differs by
// family is an overload per family job type, chosen by one std::visit (Job::visit).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "inputs/input_file.hpp"
#include "inputs/piece_kind.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv::host {

// Curves under a mask.
struct CurveJob {
  using Scheme = MaskScheme;
  using Batch = CurveBatch;
  static constexpr const char* kInputs = "curves";  // what the job refines, in messages
  static constexpr int kMaxLevels = 30;             // points grow as 2^L
  static constexpr bool kIndexedMesh = false;       // refine_indexed takes IFS jobs only
  static constexpr bool kOffsetsFile = true;        // npy and raw write the offsets beside

  MaskScheme scheme;
  CurveBatch batch;
  // Per curve of an inline "curves" array, the field its points came from ("curves[2].points"
  // or "curves[2].points_file (star.csv)"); empty for a batch of .npy files.
  std::vector<std::string> curve_fields;
};

// Pieces (tuples of points) under an IFS.
struct PieceJob {
  using Scheme = IfsScheme;
  using Batch = PieceBatch;
  static constexpr const char* kInputs = "pieces";
  static constexpr int kMaxLevels = 64;  // pieces grow as m^L (m = 1 stays at 1)
  static constexpr bool kIndexedMesh = true;
  static constexpr bool kOffsetsFile = false;

  IfsScheme scheme;
  PieceBatch batch;
  bool bezier = false;                   // the pieces are Bezier control polygons (drawn as curves)
  PieceKind piece = PieceKind::Polygon;  // what a piece is, for OBJ, PLY and SVG (spec "piece")
};

struct Job {
  std::string label;  // the spec file as given, for messages
  int levels = 0;
  // The files it reads: the spec first, then each points, batch or pieces file.
  std::vector<InputFile> inputs;
  std::variant<CurveJob, PieceJob> family;

  // Calls `f` with the family job (const CurveJob& or const PieceJob&).
  template <typename F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), family);
  }
  template <typename F>
  bool is() const {
    return std::holds_alternative<F>(family);
  }
  template <typename F>
  const F& as() const {
    return std::get<F>(family);
  }

  int dim() const {
    return visit([](const auto& f) { return f.batch.dim; });
  }
  // The rounding growth per level of the scheme (for tolerances).
  double growth() const {
    return visit([](const auto& f) { return f.scheme.growth(); });
  }
  // The largest |coordinate| of the input.
  double max_abs_input() const;
  // "bspline degree 3", "sierpinski", ...
  const std::string& scheme_name() const {
    return visit([](const auto& f) -> const std::string& { return f.scheme.name; });
  }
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

// The result of one job: one batch per level returned, of the job's family.
struct JobResult {
  std::variant<std::vector<CurveBatch>, std::vector<PieceBatch>> levels;
  std::size_t level_count() const {
    return std::visit([](const auto& l) { return l.size(); }, levels);
  }
  // The family's levels: JobResult::of<CurveJob>().
  template <typename F>
  const std::vector<typename F::Batch>& of() const {
    return std::get<std::vector<typename F::Batch>>(levels);
  }
};

// Calls `f(family_job, levels)` with the job's family job and the result's levels of it.
template <typename F>
decltype(auto) visit_result(const Job& job, const JobResult& result, F&& f) {
  return job.visit([&](const auto& family) -> decltype(auto) {
    return f(family, result.of<std::decay_t<decltype(family)>>());
  });
}

// Runs the job on the refiner. Engine input errors get the spec's name in front.
JobResult run_job(Refiner& refiner, const Job& job, const RefineOptions& options);
// The job's last level as an indexed mesh (Refiner::refine_indexed; IFS jobs: std::logic_error
// for curves, which the CLI refuses first).
IndexedPieces indexed_job(Refiner& refiner, const Job& job, const RefineOptions& options);
// The job's plan (Refiner::summarize), with the same error messages.
JobSummary summarize_job(Refiner& refiner, const Job& job, const RefineOptions& options);
// Streams the job's last level into `sink` (Refiner::stream), with the same error messages.
StreamReport stream_job(Refiner& refiner, const Job& job, const RefineOptions& options,
                        ResultSink& sink);

}  // namespace subdiv::host
