// The streamer, white-box: a stream plans each chunk once, when it measures it, and runs that
// plan; its output is the whole job's, bit for bit. The runner here is the CPU reference with
// counters, so that what is planned where can be counted.
#include <gtest/gtest.h>

#include <memory>

#include "family/curves.hpp"
#include "family/pieces.hpp"
#include "streamer.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// Every coordinate a stream delivers, in order.
class Collect : public ResultSink {
 public:
  void begin(const ResultLayout&) override {}
  void write(std::span<const double> coords) override {
    coords_.insert(coords_.end(), coords.begin(), coords.end());
  }
  const std::vector<double>& coords() const { return coords_; }

 private:
  std::vector<double> coords_;
};

// Counts the plans a stream makes while measuring and while running.
struct Counts {
  int measured = 0;       // plans made by measure
  int runs = 0;           // refines
  int planned_again = 0;  // refines given no kept plan, which plan there
};

template <typename F>
ChunkRunner<F> counting_runner(const typename F::Scheme& scheme, Counts& counts) {
  ChunkRunner<F> runner;
  const auto plan = [&scheme](const typename F::Batch& batch, int levels) {
    return std::make_shared<const typename F::Plan>(plan_or_throw(F::plan(
        scheme, batch, levels, Precision::F64, PlanLimits::unlimited(), KernelChoice{}, {})));
  };
  runner.measure = [&counts, plan](const typename F::Batch& batch, int levels, std::uint64_t) {
    ++counts.measured;
    MeasuredPlan<F> m;
    m.plan = plan(batch, levels);
    m.measured.bytes = F::device_bytes(*m.plan);
    return m;
  };
  runner.refine = [&counts, &scheme, plan](const typename F::Batch& batch, int levels,
                                           typename ChunkRunner<F>::PlanPtr kept,
                                           typename F::Batch& out) {
    ++counts.runs;
    if (!kept) ++counts.planned_again;
    // The kept plan is the one of this batch: what planning it again would give.
    if (kept) {
      const auto again = plan(batch, levels);
      EXPECT_EQ(F::device_bytes(*kept), F::device_bytes(*again));
      EXPECT_EQ(kept->levels.size(), again->levels.size());
    }
    out = F::reference(scheme, batch, levels, false).back();
  };
  runner.plan_bytes = [](const typename F::Plan& p) { return F::plan_host_bytes(p); };
  return runner;
}

// A job planned and streamed through `runner` in chunks of at most `chunk_points` outputs, with
// memory to spare: how it was cut, what was planned before it ran, and what it delivered.
struct Streamed {
  std::size_t chunks = 0;
  int split_level = 0;
  int measured = 0;  // plans made before the run
  StreamReport report;
  std::vector<double> coords;
};

template <typename F>
Streamed stream_through(const ChunkRunner<F>& runner, const Counts& counts,
                        const typename F::Scheme& scheme, const typename F::Batch& batch,
                        int levels, std::uint64_t chunk_points) {
  StreamMemory memory;
  memory.limit = std::uint64_t{1} << 40;
  memory.max_chunk_points = chunk_points;
  PlannedStream<F> planned = plan_stream<F>(scheme, batch, levels, memory, runner);
  Streamed s;
  s.chunks = planned.plan.chunks.size();
  s.split_level = planned.plan.split_level;
  s.measured = counts.measured;
  Collect sink;
  s.report = run_stream<F>(std::move(planned), batch, levels, runner, sink);
  s.coords = sink.coords();
  return s;
}

TEST(Streamer, EachChunkOfCurvesIsPlannedOnceAndRunsThatPlan) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  CurveBatch batch = random_curves(rng, 2, 37, 5, 90, 0.4);
  const CurveBatch longer = random_curves(rng, 2, 1, 2001, 2001, 1.0);  // cut into windows
  batch.add_curve(longer.coords, true);
  const MaskScheme scheme = MaskScheme::bspline(3);
  const int levels = 4;

  Counts counts;
  const ChunkRunner<Curves> runner = counting_runner<Curves>(scheme, counts);
  // Many chunks: runs of whole curves and windows.
  const Streamed s = stream_through<Curves>(runner, counts, scheme, batch, levels, 3000);
  ASSERT_GT(s.chunks, 5u);
  EXPECT_EQ(s.measured, static_cast<int>(s.chunks) + (s.split_level > 0 ? 1 : 0));
  EXPECT_EQ(s.report.chunks, s.chunks);
  EXPECT_EQ(counts.runs, counts.measured);  // one run per plan made
  EXPECT_EQ(counts.planned_again, 0);
  EXPECT_EQ(s.coords, Curves::reference(scheme, batch, levels, false).back().coords);
}

TEST(Streamer, AlikeSubtreesShareOnePlan) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const PieceBatch batch = random_pieces(rng, 2, 3, 7, 0.0, 1.0);
  const IfsScheme scheme = IfsScheme::sierpinski();
  const int levels = 6;

  Counts counts;
  const ChunkRunner<Pieces> runner = counting_runner<Pieces>(scheme, counts);
  // Subtrees of 3^4 pieces below a split level.
  const Streamed s = stream_through<Pieces>(runner, counts, scheme, batch, levels, 3 * 81);
  ASSERT_GT(s.chunks, 3u);
  ASSERT_GT(s.split_level, 0);
  // The split level's plan, and one per distinct chunk size (the last chunk may hold fewer).
  EXPECT_LE(s.measured, 3);
  EXPECT_EQ(counts.runs, static_cast<int>(s.chunks) + 1);
  EXPECT_EQ(counts.planned_again, 0);
  EXPECT_EQ(s.coords, Pieces::reference(scheme, batch, levels, false).back().coords);
}

TEST(Streamer, PlansTooLargeToKeepArePlannedWhenTheirChunkRuns) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const CurveBatch batch = random_curves(rng, 3, 60, 8, 60, 0.5);
  const MaskScheme scheme = MaskScheme::four_point();
  const int levels = 3;

  Counts counts;
  ChunkRunner<Curves> runner = counting_runner<Curves>(scheme, counts);
  runner.plan_bytes = [](const MaskPlan&) { return kKeptPlanBytes + 1; };  // none is kept
  const Streamed s = stream_through<Curves>(runner, counts, scheme, batch, levels, 1000);
  ASSERT_GT(s.chunks, 2u);
  EXPECT_EQ(counts.planned_again, static_cast<int>(s.chunks));
  EXPECT_EQ(s.coords, Curves::reference(scheme, batch, levels, false).back().coords);
}

}  // namespace
}  // namespace subdiv::test
