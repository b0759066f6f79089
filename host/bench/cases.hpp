// The cases of `subdiv bench`: names, schemes, sizes, and their deterministic inputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv::host {

// What a case runs: a mask job or an IFS job through PreparedJob, the small-job latency of
// Refiner::refine, or `subdiv refine` end to end as a child process.
enum class CaseKind { Mask, Ifs, Latency, CliRefine };

// How a case's input points are made.
enum class InputKind {
  Random,  // splitmix64 from kBenchSeed, coordinates uniform in [-1, 1)
  Peer,    // the peer formula: x_i = sin(0.001 i), y_i = cos(0.0007 i) (bench/peers.py)
  Shape,   // IFS roots: one fixed triangle (Random for Bezier pieces)
};

inline constexpr std::uint64_t kBenchSeed = 20240607;

struct BenchCase {
  std::string name;
  CaseKind kind = CaseKind::Mask;
  std::string scheme;  // "bspline", "four_point", "sierpinski", "four_thirds", "bezier"
  std::string form;    // IFS: "matrix", "stacked" or "indexed" (stacked, an indexed mesh out)
  int degree = -1;     // B-spline or Bezier degree; -1 when the scheme has none
  bool closed = false;
  int dim = 2;
  int levels = 1;
  Precision precision = Precision::F32;
  InputKind input = InputKind::Random;
  // Curves (or root pieces) and control points per curve, in the full run and in --quick.
  std::size_t items = 1, item_points = 0;
  std::size_t quick_items = 1, quick_item_points = 0;
  bool in_quick = false;  // part of the --quick default selection
  // Cases a target compares (the batch and the long curve; the four maps' forms) share a
  // family: when they run one after another, their timed runs take turns, so that a drift of
  // the machine's speed affects them alike.
  std::string family;
  std::string description;

  std::size_t items_for(bool quick) const { return quick ? quick_items : items; }
  std::size_t item_points_for(bool quick) const { return quick ? quick_item_points : item_points; }
};

// Every case, in the order they run.
const std::vector<BenchCase>& bench_cases();

MaskScheme mask_of(const BenchCase& c);
IfsScheme ifs_of(const BenchCase& c);
// The case's input at its full or quick size, identical on every run and machine.
CurveBatch curves_of(const BenchCase& c, bool quick);
PieceBatch pieces_of(const BenchCase& c, bool quick);

// Points of every curve of `input` after `level` levels, and the logical bytes of the job:
// every level reads the previous level and writes its own (`scalar` bytes a coordinate).
std::uint64_t mask_points(const CurveBatch& input, int support, int level);
double mask_bytes(const CurveBatch& input, int support, int levels, std::size_t scalar);

// A deterministic generator (splitmix64): the same numbers everywhere.
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();                                 // [0, 1)
  double symmetric() { return 2 * uniform() - 1; }  // [-1, 1)
  std::uint64_t below(std::uint64_t n);             // [0, n), n > 0

 private:
  std::uint64_t state_;
};

}  // namespace subdiv::host
