#include "bench/verification.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <span>
#include <vector>

#include "bench/cases.hpp"
#include "bench/timing.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"

namespace subdiv::host {

namespace {

constexpr double kFullCheckBudgetMs = 2000;  // auto: the whole reference when its estimate is less

// Tracks the largest |gpu - reference| and the first index where it exceeds the tolerance.
struct Comparison {
  double tolerance = 0;
  double worst = 0;
  std::string failure;

  void add(double gpu, double expected, std::uint64_t point, int coordinate) {
    double d = std::abs(gpu - expected);
    if (std::isnan(d)) d = INFINITY;
    if (d > worst) worst = d;
    if (d > tolerance && failure.empty()) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "point %llu coordinate %d: gpu %.9g, reference %.17g, error %.3g over the "
                    "tolerance %.3g",
                    static_cast<unsigned long long>(point), coordinate, gpu, expected, d,
                    tolerance);
      failure = text;
    }
  }
};

double max_abs_of(const std::vector<double>& coords) {
  double m = 0;
  for (double x : coords) m = std::max(m, std::abs(x));
  return m;
}

// Scalars computed by all levels of a curve of n points (for the reference-time estimate).
double curve_work(std::uint64_t n, int support, bool closed, int levels, int dim) {
  double work = 0;
  for (int l = 1; l <= levels; ++l)
    work += static_cast<double>(refined_size(n, closed, support, l)) * dim;
  return work;
}

double batch_work(const CurveBatch& batch, int support, int levels) {
  double work = 0;
  for (std::size_t c = 0; c < batch.curve_count(); ++c)
    work += curve_work(batch.curve_size(c), support, batch.closed[c] != 0, levels, batch.dim);
  return work;
}

// Distinct indices in [0, n): all of them when n <= count, else `count` chosen by `rng`.
std::vector<std::size_t> choose(std::size_t n, std::size_t count, SplitMix& rng) {
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  if (n <= count) return all;
  for (std::size_t i = 0; i < count; ++i) std::swap(all[i], all[i + rng.below(n - i)]);
  all.resize(count);
  std::sort(all.begin(), all.end());
  return all;
}

std::string percent(double part, double whole) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g%%", 100.0 * part / whole);
  return text;
}

// What verify() asks of a family, for curves: the expected shape, the sample and its check.
class CurveCheck {
 public:
  using Scheme = MaskScheme;
  using Batch = CurveBatch;

  CurveCheck(const MaskScheme& scheme, const CurveBatch& input, int levels)
      : scheme_(scheme), input_(input), levels_(levels), K_(scheme.support()) {}

  static std::vector<CurveBatch> reference(const MaskScheme& s, const CurveBatch& b, int levels) {
    return reference::refine_curves(s, b, levels);
  }

  // Why the device's result has the wrong shape; empty when it has the right one.
  std::string shape_failure(const CurveBatch& gpu) const {
    if (gpu.curve_count() != input_.curve_count() || gpu.dim != input_.dim)
      return "the device returned " + std::to_string(gpu.curve_count()) + " curves, expected " +
             std::to_string(input_.curve_count());
    for (std::size_t c = 0; c < input_.curve_count(); ++c) {
      const std::uint64_t expected =
          refined_size(input_.curve_size(c), input_.closed[c] != 0, K_, levels_);
      if (gpu.curve_size(c) != expected)
        return "curve " + std::to_string(c) + " has " + std::to_string(gpu.curve_size(c)) +
               " points, expected " + std::to_string(expected);
    }
    return {};
  }

  double full_work() const { return batch_work(input_, K_, levels_); }

  // The sample: whole curves of a batch, or windows of the control polygon of long curves. A
  // window of w consecutive control points, refined as an open curve, gives a stretch of the
  // curve's level-L points: the open output m = K-2 .. 2w-1 of a window at a is b_{m + 2a}.
  // Returns the reference's time for the whole job, estimated from a probe of 1/16 of it (the
  // first 1/16 of the curves, or of the control points of the first curve): the sample is too
  // small to pay the whole job's cache misses.
  double sample(double full_work) {
    const std::size_t D = static_cast<std::size_t>(input_.dim);
    sample_.dim = input_.dim;
    SplitMix rng(kBenchSeed ^ 0x5a5a5a5aULL);
    if (input_.curve_count() >= 16) {
      for (std::size_t c : choose(input_.curve_count(), 256, rng)) {
        sample_.add_curve(input_.curve(c), input_.closed[c] != 0);
        windows_.push_back({c, 0, true});
      }
    } else {
      for (int i = 0; i < 64; ++i) {
        const std::size_t c = rng.below(input_.curve_count());
        const std::size_t n = input_.curve_size(c);
        const bool closed = input_.closed[c] != 0;
        const std::size_t w = std::min<std::size_t>(n, 32 + static_cast<std::size_t>(K_));
        if (w == n) {
          sample_.add_curve(input_.curve(c), closed);
          windows_.push_back({c, 0, true});
          continue;
        }
        const std::size_t a = closed ? rng.below(n) : rng.below(n - w + 1);
        std::vector<double> window(w * D);
        const std::span<const double> curve = input_.curve(c);
        for (std::size_t j = 0; j < w; ++j)
          for (std::size_t d = 0; d < D; ++d) window[j * D + d] = curve[((a + j) % n) * D + d];
        sample_.add_curve(window, false);
        std::uint64_t start = a, size = n;
        for (int l = 0; l < levels_; ++l) {
          start =
              closed ? (2 * start + static_cast<std::uint64_t>(K_) - 2) % (2 * size) : 2 * start;
          size *= 2;
        }
        windows_.push_back({c, start, false});
      }
    }
    sample_work_ = batch_work(sample_, K_, levels_);
    sample_ref_ = reference(scheme_, sample_, levels_);

    CurveBatch probe;
    probe.dim = input_.dim;
    if (input_.curve_count() >= 16) {
      for (std::size_t c = 0; c < input_.curve_count() / 16; ++c)
        probe.add_curve(input_.curve(c), input_.closed[c] != 0);
    } else {
      const std::size_t n = std::max<std::size_t>(input_.curve_size(0) / 16, K_);
      probe.add_curve(input_.curve(0).first(std::min(n, input_.curve_size(0)) * D),
                      input_.closed[0] != 0);
    }
    const double probe_work = batch_work(probe, K_, levels_);
    const BenchClock::time_point t0 = BenchClock::now();
    reference(scheme_, probe, levels_);
    const double probe_ms = ms_since(t0);
    return probe_work > 0 ? probe_ms * full_work / probe_work : 0;
  }

  double sample_work() const { return sample_work_; }

  // Compares the sample's points with the device's; returns what the sample was.
  std::string check_sample(const CurveBatch& gpu, Comparison& cmp) const {
    const std::size_t D = static_cast<std::size_t>(input_.dim);
    const CurveBatch& r = sample_ref_.back();
    double checked = 0;
    for (std::size_t s = 0; s < windows_.size(); ++s) {
      const Window& p = windows_[s];
      const std::uint64_t size = gpu.curve_size(p.curve);
      const std::size_t first = gpu.offsets[p.curve];
      const std::span<const double> expected = r.curve(s);
      const std::size_t count = expected.size() / D;
      checked += static_cast<double>(count);
      for (std::size_t j = 0; j < count; ++j) {
        const std::uint64_t index = (p.start + j) % size;
        for (std::size_t d = 0; d < D; ++d)
          cmp.add(gpu.coords[(first + index) * D + d], expected[j * D + d], first + index,
                  static_cast<int>(d));
      }
    }
    const bool whole = !windows_.empty() && windows_.front().whole;
    return "sample: " + std::to_string(windows_.size()) +
           (whole ? " whole curves" : " windows of the control polygons") + ", " +
           percent(checked, static_cast<double>(gpu.point_count())) +
           " of the output points, seeded";
  }

 private:
  struct Window {
    std::size_t curve;
    std::uint64_t start;  // index of its first output point in the curve's last level
    bool whole;
  };

  const MaskScheme& scheme_;
  const CurveBatch& input_;
  int levels_;
  int K_;
  std::vector<Window> windows_;
  CurveBatch sample_;
  double sample_work_ = 0;
  std::vector<CurveBatch> sample_ref_;
};

// The same for pieces.
class PieceCheck {
 public:
  using Scheme = IfsScheme;
  using Batch = PieceBatch;

  PieceCheck(const IfsScheme& scheme, const PieceBatch& input, int levels)
      : scheme_(scheme),
        input_(input),
        levels_(levels),
        m_(static_cast<std::uint64_t>(scheme.map_count())),
        per_piece_(static_cast<std::size_t>(input.tuple_size) * input.dim) {}

  static std::vector<PieceBatch> reference(const IfsScheme& s, const PieceBatch& b, int levels) {
    return reference::refine_pieces(s, b, levels);
  }

  std::string shape_failure(const PieceBatch& gpu) const {
    std::uint64_t fan = 1;  // m^levels
    for (int l = 0; l < levels_; ++l) fan *= m_;
    if (gpu.piece_count() != input_.piece_count() * fan || gpu.tuple_size != input_.tuple_size)
      return "the device returned " + std::to_string(gpu.piece_count()) + " pieces, expected " +
             std::to_string(input_.piece_count() * fan);
    return {};
  }

  double full_work() const { return work(static_cast<double>(input_.piece_count()), levels_); }

  // The sample: whole root pieces, or (few roots) pieces of an early level `split` refined the
  // rest of the way: piece p of level split owns pieces p m^(L-split) .. of the last level.
  // Returns the reference's time for the whole job, estimated from the sample's.
  double sample(double full_work) {
    if (input_.piece_count() < 16)
      while (split_ < levels_ && std::pow(static_cast<double>(m_), levels_ - split_) > 4096)
        ++split_;
    const PieceBatch base =
        split_ == 0 ? input_ : reference::refine_pieces(scheme_, input_, split_).back();
    SplitMix rng(kBenchSeed ^ 0xa5a5a5a5ULL);
    chosen_ = choose(base.piece_count(), split_ == 0 ? 256 : 64, rng);
    PieceBatch sample;
    sample.dim = input_.dim;
    sample.tuple_size = input_.tuple_size;
    for (std::size_t p : chosen_) {
      const std::span<const double> piece = base.piece(p);
      sample.coords.insert(sample.coords.end(), piece.begin(), piece.end());
    }
    const int rest = levels_ - split_;
    sample_work_ = work(static_cast<double>(chosen_.size()), rest);
    const BenchClock::time_point t0 = BenchClock::now();
    sample_ref_ = reference(scheme_, sample, rest);
    const double sample_ms = ms_since(t0);
    return sample_work_ > 0 ? sample_ms * full_work / sample_work_ : 0;
  }

  double sample_work() const { return sample_work_; }

  std::string check_sample(const PieceBatch& gpu, Comparison& cmp) const {
    std::uint64_t sub_fan = 1;
    for (int l = 0; l < levels_ - split_; ++l) sub_fan *= m_;
    const std::vector<double>& r = sample_ref_.back().coords;
    const std::size_t D = static_cast<std::size_t>(input_.dim);
    for (std::size_t s = 0; s < chosen_.size(); ++s) {
      const std::size_t gpu_first = chosen_[s] * sub_fan * per_piece_;
      const std::size_t ref_first = s * sub_fan * per_piece_;
      for (std::size_t i = 0; i < sub_fan * per_piece_; ++i)
        cmp.add(gpu.coords[gpu_first + i], r[ref_first + i], (gpu_first + i) / D,
                static_cast<int>(i % D));
    }
    return "sample: " + std::to_string(chosen_.size()) +
           (split_ == 0 ? " root pieces"
                        : " pieces of level " + std::to_string(split_) + " refined to the end") +
           ", " +
           percent(static_cast<double>(chosen_.size() * sub_fan),
                   static_cast<double>(gpu.piece_count())) +
           " of the output, seeded";
  }

 private:
  // Scalars computed by `l` levels of `roots` pieces.
  double work(double roots, int l) const {
    double total = 0, pieces = roots;
    for (int i = 1; i <= l; ++i) total += (pieces *= static_cast<double>(m_));
    return total * static_cast<double>(per_piece_);
  }

  const IfsScheme& scheme_;
  const PieceBatch& input_;
  int levels_;
  std::uint64_t m_;
  std::size_t per_piece_;
  int split_ = 0;
  std::vector<std::size_t> chosen_;
  double sample_work_ = 0;
  std::vector<PieceBatch> sample_ref_;
};

void finish(Verification& v, const Comparison& cmp) {
  v.max_error = cmp.worst;
  v.failure = cmp.failure;
  v.ok = cmp.failure.empty();
}

// Either family: the shape first, then the whole reference when it is quick enough (or asked
// for), else the family's sample.
template <typename Check>
Verification verify_with(const typename Check::Scheme& scheme, const typename Check::Batch& input,
                         const typename Check::Batch& gpu, int levels, Precision precision,
                         VerifyMode mode) {
  Verification v;
  v.tolerance = tolerance(precision, levels, scheme.growth(), max_abs_of(input.coords));
  Comparison cmp{v.tolerance, 0, {}};
  Check check(scheme, input, levels);
  v.failure = check.shape_failure(gpu);
  if (!v.failure.empty()) return v;
  const double full_work = check.full_work();
  const double estimate = check.sample(full_work);
  const bool full = mode == VerifyMode::Full ||
                    (mode == VerifyMode::Auto &&
                     (estimate <= kFullCheckBudgetMs || check.sample_work() >= full_work / 2));
  if (full) {
    const BenchClock::time_point t1 = BenchClock::now();
    const auto ref = Check::reference(scheme, input, levels);
    v.cpu_ms = ms_since(t1);
    v.method = "full";
    const std::vector<double>& r = ref.back().coords;
    const std::vector<double>& g = gpu.coords;
    const std::size_t D = static_cast<std::size_t>(input.dim);
    if (r.size() != g.size()) {
      v.failure = "the reference has " + std::to_string(r.size() / D) + " points, the device " +
                  std::to_string(g.size() / D);
      return v;
    }
    for (std::size_t i = 0; i < r.size(); ++i) cmp.add(g[i], r[i], i / D, static_cast<int>(i % D));
    finish(v, cmp);
    return v;
  }
  v.sampled = true;
  v.cpu_ms = estimate;
  v.cpu_estimated = true;
  v.method = check.check_sample(gpu, cmp);
  finish(v, cmp);
  return v;
}

}  // namespace

Verification verify(const MaskScheme& scheme, const CurveBatch& input, const CurveBatch& gpu,
                    int levels, Precision precision, VerifyMode mode) {
  return verify_with<CurveCheck>(scheme, input, gpu, levels, precision, mode);
}

Verification verify(const IfsScheme& scheme, const PieceBatch& input, const PieceBatch& gpu,
                    int levels, Precision precision, VerifyMode mode) {
  return verify_with<PieceCheck>(scheme, input, gpu, levels, precision, mode);
}

}  // namespace subdiv::host
