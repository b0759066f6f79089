// CSV output, one row per output point, streamed row by row.
//   curves: curve,index,x[,y,z,w]        (curves in input order, index as docs/conventions.md)
//   pieces: root,piece,vertex,x[,y,z,w]  (by root, then piece in the order of docs/conventions.md,
//   then vertex)
// With all levels, a leading "level" column and the levels in order, the input first.
#pragma once

#include <cstdio>
#include <span>
#include <variant>

#include "inputs/job.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// The index columns of a row, per family: a curve and the index in it, or a root, the piece
// under it and the vertex. begin() starts a level; put() writes one point's columns.
struct CurveColumns {
  static constexpr const char* kHeader = "curve,index";
  std::size_t curve = 0;
  void begin(const ResultLayout&) { curve = 0; }
  void put(std::FILE* out, const ResultLayout& layout, std::uint64_t point);
};
struct PieceColumns {
  static constexpr const char* kHeader = "root,piece,vertex";
  std::uint64_t r = 0, per_root = 0;
  void begin(const ResultLayout& layout);
  void put(std::FILE* out, const ResultLayout& layout, std::uint64_t point) const;
};
CurveColumns csv_columns(const CurveJob&);
PieceColumns csv_columns(const PieceJob&);

// Rows of one or more levels, the points of each coming in order in any number of parts.
class CsvWriter {
 public:
  CsvWriter(std::FILE* out, const Job& job, int digits, bool level_column);
  // The header line; once, first.
  void header();
  // Starts a level of this layout (rows then count from its first point).
  void begin_level(const ResultLayout& layout, int level);
  // The rows of the next points of the level (dim coordinates each).
  void write(std::span<const double> coords);
  // Checks that the level's points all came (std::logic_error otherwise: a caller's bug).
  void finish() const;

 private:
  std::FILE* out_;
  std::variant<CurveColumns, PieceColumns> columns_;  // the job's family's
  int dim_;
  int digits_;
  bool level_column_;
  int level_ = 0;
  ResultLayout layout_;
  std::uint64_t point_ = 0;  // the level's next point
};

void write_csv(std::FILE* out, const Job& job, const JobResult& result, int digits,
               bool all_levels);

}  // namespace subdiv::host
