#include "bench/cases.hpp"

#include <algorithm>
#include <cmath>

#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

constexpr std::uint64_t kFullTarget = std::uint64_t{1} << 24;   // ~16 M output points
constexpr std::uint64_t kQuickTarget = std::uint64_t{1} << 20;  // ~1 M in --quick

int support_of(const std::string& scheme, int degree) {
  return scheme == "four_point" ? 7 : degree + 2;
}

// Control points of one curve whose last level holds about `target` points.
std::uint64_t control_points_for(std::uint64_t target, int support, bool closed, int levels) {
  const std::uint64_t scale = std::uint64_t{1} << levels;
  if (closed) return std::max<std::uint64_t>(1, target / scale);
  // Open: n_L = 2^L n - (K - 2)(2^L - 1).
  const std::uint64_t lost = static_cast<std::uint64_t>(support - 2) * (scale - 1);
  return (target + lost + scale - 1) / scale;
}

std::string level_suffix(int dim, int levels) {
  return "-d" + std::to_string(dim) + "-L" + std::to_string(levels);
}

BenchCase long_curve(const std::string& name, const std::string& scheme, int degree, bool closed,
                     int dim, int levels) {
  BenchCase c;
  c.name = name;
  c.kind = CaseKind::Mask;
  c.scheme = scheme;
  c.degree = degree;
  c.closed = closed;
  c.dim = dim;
  c.levels = levels;
  const int k = support_of(scheme, degree);
  c.item_points = control_points_for(kFullTarget, k, closed, levels);
  c.quick_item_points = control_points_for(kQuickTarget, k, closed, levels);
  c.description =
      std::string("one ") + (closed ? "closed" : "open") + " curve, " +
      (scheme == "four_point" ? "4-point mask" : "B-spline degree " + std::to_string(degree)) +
      ", ~16 M output points (--quick ~1 M)";
  return c;
}

BenchCase ifs_case(const std::string& name, const std::string& scheme, const std::string& form,
                   int degree, int levels, std::size_t roots, std::size_t quick_roots,
                   const std::string& description) {
  BenchCase c;
  c.name = name;
  c.kind = CaseKind::Ifs;
  c.scheme = scheme;
  c.form = form;
  c.degree = degree;
  c.dim = 2;
  c.levels = levels;
  c.input = scheme == "bezier" ? InputKind::Random : InputKind::Shape;
  c.items = roots;
  c.quick_items = quick_roots;
  c.description = description;
  return c;
}

BenchCase as_f64(BenchCase c) {
  c.name += "-f64";
  c.precision = Precision::F64;
  c.family.clear();
  c.description += ", float64";
  return c;
}

std::vector<BenchCase> make_cases() {
  std::vector<BenchCase> cases;
  for (int degree : {1, 2, 3, 5})
    for (bool closed : {false, true})
      for (int dim : {2, 3})
        for (int levels : {1, 4, 8})
          cases.push_back(long_curve("bspline" + std::to_string(degree) +
                                         (closed ? "-closed" : "-open") + level_suffix(dim, levels),
                                     "bspline", degree, closed, dim, levels));
  // 4-D, which the kernel targets name beside 2-D: the single level and eight fused.
  for (int degree : {1, 2, 3, 5})
    for (int levels : {1, 8})
      cases.push_back(
          long_curve("bspline" + std::to_string(degree) + "-open" + level_suffix(4, levels),
                     "bspline", degree, false, 4, levels));
  for (bool closed : {false, true})
    cases.push_back(
        long_curve(std::string("fourpoint") + (closed ? "-closed" : "-open") + level_suffix(2, 8),
                   "four_point", -1, closed, 2, 8));

  BenchCase batch;
  batch.name = "batch100k-bspline3-d2-L5";
  batch.scheme = "bspline";
  batch.degree = 3;
  batch.levels = 5;
  batch.items = 100000;
  batch.item_points = 16;
  batch.quick_items = 6250;
  batch.quick_item_points = 16;
  batch.description = "100,000 open curves of 16 points, cubic (--quick: 6,250)";
  batch.family = "batch-and-long-curve";
  cases.push_back(batch);
  BenchCase long_one = batch;
  long_one.name = "long-bspline3-d2-L5";
  long_one.items = long_one.quick_items = 1;
  const auto out_per_curve = refined_size(16, false, 5, 5);
  long_one.item_points = control_points_for(batch.items * out_per_curve, 5, false, 5);
  long_one.quick_item_points = control_points_for(batch.quick_items * out_per_curve, 5, false, 5);
  long_one.description = "one open cubic curve with the batch's output size";
  cases.push_back(long_one);

  cases.push_back(ifs_case("sierpinski-L12", "sierpinski", "matrix", -1, 12, 1, 1,
                           "Sierpinski triangle, one root"));
  cases.push_back(ifs_case("sierpinski-L14", "sierpinski", "matrix", -1, 14, 1, 1,
                           "Sierpinski triangle, one root"));
  cases.push_back(ifs_case("fourthirds-matrix-L11", "four_thirds", "matrix", -1, 11, 1, 1,
                           "the four maps with thirds, 4 matrices (12 points per parent)"));
  cases.push_back(ifs_case("fourthirds-stacked-L11", "four_thirds", "stacked", -1, 11, 1, 1,
                           "the four maps with thirds, stacked (9 points per parent)"));
  cases.push_back(ifs_case("fourthirds-indexed-L11", "four_thirds", "indexed", -1, 11, 1, 1,
                           "the four maps with thirds, stacked, as an indexed mesh: the last "
                           "level's 9 distinct points per parent, the pieces by index"));
  for (BenchCase& c : cases)
    if (c.name.rfind("fourthirds-", 0) == 0) c.family = "fourthirds-L11";
  cases.push_back(ifs_case("bezier3-10k-L8", "bezier", "matrix", 3, 8, 10000, 625,
                           "cubic Bezier, 10,000 random pieces (--quick: 625)"));

  BenchCase peer = long_curve("peer-cubic", "bspline", 3, false, 2, 8);
  peer.input = InputKind::Peer;
  peer.item_points = 65536;
  peer.quick_item_points = 4096;
  peer.description =
      "bench/peers.py's curve: x_i = sin(0.001 i), y_i = cos(0.0007 i), i < 65536 (--quick "
      "4096), open cubic";
  cases.push_back(peer);

  for (const char* name : {"bspline3-open-d2-L8", "bspline3-closed-d3-L8", "bspline5-closed-d2-L4",
                           "fourpoint-open-d2-L8", "batch100k-bspline3-d2-L5", "sierpinski-L12",
                           "fourthirds-stacked-L11", "bezier3-10k-L8"})
    for (const BenchCase& c : std::vector<BenchCase>(cases))
      if (c.name == name) cases.push_back(as_f64(c));

  BenchCase latency;
  latency.name = "latency-100pts-L4";
  latency.kind = CaseKind::Latency;
  latency.scheme = "bspline";
  latency.degree = 3;
  latency.levels = 4;
  latency.item_points = latency.quick_item_points = 100;
  latency.description =
      "one open cubic curve of 100 points, L = 4, through Refiner::refine, warm (median of 200)";
  cases.push_back(latency);
  BenchCase cli = latency;
  cli.name = "cli-refine-small";
  cli.kind = CaseKind::CliRefine;
  cli.description =
      "`subdiv refine` of the same curve end to end, a child process (median of 10, pipeline "
      "cache warm); cpu: the same with --backend cpu";
  cases.push_back(cli);

  for (const char* name :
       {"bspline3-open-d2-L8", "bspline3-closed-d3-L4", "bspline1-open-d2-L1",
        "bspline5-closed-d2-L8", "fourpoint-closed-d2-L8", "batch100k-bspline3-d2-L5",
        "long-bspline3-d2-L5", "sierpinski-L12", "bezier3-10k-L8", "peer-cubic",
        "bspline3-open-d2-L8-f64", "latency-100pts-L4", "cli-refine-small"})
    for (BenchCase& c : cases)
      if (c.name == name) c.in_quick = true;
  return cases;
}

}  // namespace

std::uint64_t SplitMix::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double SplitMix::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

std::uint64_t SplitMix::below(std::uint64_t n) { return next() % n; }

const std::vector<BenchCase>& bench_cases() {
  static const std::vector<BenchCase> cases = make_cases();
  return cases;
}

std::uint64_t mask_points(const CurveBatch& input, int support, int level) {
  std::uint64_t total = 0;
  for (std::size_t c = 0; c < input.curve_count(); ++c)
    total += refined_size(input.curve_size(c), input.closed[c] != 0, support, level);
  return total;
}

// Logical bytes of the job: every level reads the previous level and writes its own.
double mask_bytes(const CurveBatch& input, int support, int levels, std::size_t scalar) {
  double total = 0;
  for (int l = 1; l <= levels; ++l)
    total +=
        static_cast<double>(mask_points(input, support, l - 1) + mask_points(input, support, l));
  return total * input.dim * static_cast<double>(scalar);
}

MaskScheme mask_of(const BenchCase& c) {
  if (c.scheme == "four_point") return MaskScheme::four_point();
  if (c.scheme == "bspline") return MaskScheme::bspline(c.degree);
  throw InputError("bench case " + c.name + ": not a mask scheme");
}

IfsScheme ifs_of(const BenchCase& c) {
  if (c.scheme == "sierpinski") return IfsScheme::sierpinski();
  if (c.scheme == "four_thirds") return IfsScheme::four_thirds(c.form != "matrix");
  if (c.scheme == "bezier") return IfsScheme::bezier(c.degree);
  throw InputError("bench case " + c.name + ": not an IFS scheme");
}

CurveBatch curves_of(const BenchCase& c, bool quick) {
  CurveBatch batch;
  batch.dim = c.dim;
  const std::size_t items = c.items_for(quick);
  const std::size_t n = c.item_points_for(quick);
  const auto dim = static_cast<std::size_t>(c.dim);
  batch.coords.resize(items * n * dim);
  batch.offsets.resize(items + 1);
  batch.closed.assign(items, c.closed ? 1 : 0);
  for (std::size_t i = 0; i <= items; ++i) batch.offsets[i] = i * n;
  if (c.input == InputKind::Peer) {
    for (std::size_t i = 0; i < items * n; ++i) {
      const double t = static_cast<double>(i % n);
      batch.coords[i * dim] = std::sin(0.001 * t);
      if (dim > 1) batch.coords[i * dim + 1] = std::cos(0.0007 * t);
      for (std::size_t d = 2; d < dim; ++d) batch.coords[i * dim + d] = 0;
    }
  } else {
    SplitMix rng(kBenchSeed);
    for (double& x : batch.coords) x = rng.symmetric();
  }
  return batch;
}

PieceBatch pieces_of(const BenchCase& c, bool quick) {
  const IfsScheme scheme = ifs_of(c);
  PieceBatch batch;
  batch.dim = c.dim;
  batch.tuple_size = scheme.tuple_size;
  const std::size_t items = c.items_for(quick);
  const std::size_t per_piece = static_cast<std::size_t>(scheme.tuple_size) * c.dim;
  batch.coords.resize(items * per_piece);
  if (c.input == InputKind::Shape && scheme.tuple_size == 3 && c.dim == 2) {
    const double triangle[6] = {0, 0, 1, 0, 0.5, 0.8660254037844386};
    for (std::size_t t = 0; t < items; ++t)
      for (std::size_t i = 0; i < 6; ++i) batch.coords[t * 6 + i] = triangle[i];
  } else {
    SplitMix rng(kBenchSeed);
    for (double& x : batch.coords) x = rng.symmetric();
  }
  return batch;
}

}  // namespace subdiv::host
