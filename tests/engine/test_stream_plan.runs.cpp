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

TEST(Streamer, EachChunkOfCurvesIsPlannedOnceAndRunsThatPlan) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  CurveBatch batch = random_curves(rng, 2, 37, 5, 90, 0.4);
  const CurveBatch longer = random_curves(rng, 2, 1, 2001, 2001, 1.0);  // cut into windows
  batch.add_curve(longer.coords, true);
  const MaskScheme scheme = MaskScheme::bspline(3);
  const int levels = 4;

  StreamMemory memory;
  memory.limit = std::uint64_t{1} << 40;
  memory.max_chunk_points = 3000;  // many chunks: runs of whole curves and windows
  Counts counts;
  const ChunkRunner<Curves> runner = counting_runner<Curves>(scheme, counts);
  PlannedStream<Curves> planned = plan_stream<Curves>(scheme, batch, levels, memory, runner);
  const std::size_t chunks = planned.plan.chunks.size();
  const int split = planned.plan.split_level;
  ASSERT_GT(chunks, 5u);
  EXPECT_EQ(counts.measured, static_cast<int>(chunks) + (split > 0 ? 1 : 0));

  Collect sink;
  const StreamReport report = run_stream<Curves>(std::move(planned), batch, levels, runner, sink);
  EXPECT_EQ(report.chunks, chunks);
  EXPECT_EQ(counts.runs, counts.measured);  // one run per plan made
  EXPECT_EQ(counts.planned_again, 0);
  EXPECT_EQ(sink.coords(), Curves::reference(scheme, batch, levels, false).back().coords);
}

TEST(Streamer, AlikeSubtreesShareOnePlan) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const PieceBatch batch = random_pieces(rng, 2, 3, 7, 0.0, 1.0);
  const IfsScheme scheme = IfsScheme::sierpinski();
  const int levels = 6;

  StreamMemory memory;
  memory.limit = std::uint64_t{1} << 40;
  memory.max_chunk_points = 3 * 81;  // subtrees of 3^4 pieces below a split level
  Counts counts;
  const ChunkRunner<Pieces> runner = counting_runner<Pieces>(scheme, counts);
  PlannedStream<Pieces> planned = plan_stream<Pieces>(scheme, batch, levels, memory, runner);
  const std::size_t chunks = planned.plan.chunks.size();
  ASSERT_GT(chunks, 3u);
  ASSERT_GT(planned.plan.split_level, 0);
  // The split level's plan, and one per distinct chunk size (the last chunk may hold fewer).
  EXPECT_LE(counts.measured, 3);

  Collect sink;
  run_stream<Pieces>(std::move(planned), batch, levels, runner, sink);
  EXPECT_EQ(counts.runs, static_cast<int>(chunks) + 1);
  EXPECT_EQ(counts.planned_again, 0);
  EXPECT_EQ(sink.coords(), Pieces::reference(scheme, batch, levels, false).back().coords);
}

TEST(Streamer, PlansTooLargeToKeepArePlannedWhenTheirChunkRuns) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const CurveBatch batch = random_curves(rng, 3, 60, 8, 60, 0.5);
  const MaskScheme scheme = MaskScheme::four_point();
  const int levels = 3;

  StreamMemory memory;
  memory.limit = std::uint64_t{1} << 40;
  memory.max_chunk_points = 1000;
  Counts counts;
  ChunkRunner<Curves> runner = counting_runner<Curves>(scheme, counts);
  runner.plan_bytes = [](const MaskPlan&) { return kKeptPlanBytes + 1; };  // none is kept
  PlannedStream<Curves> planned = plan_stream<Curves>(scheme, batch, levels, memory, runner);
  const std::size_t chunks = planned.plan.chunks.size();
  ASSERT_GT(chunks, 2u);

  Collect sink;
  run_stream<Curves>(std::move(planned), batch, levels, runner, sink);
  EXPECT_EQ(counts.planned_again, static_cast<int>(chunks));
  EXPECT_EQ(sink.coords(), Curves::reference(scheme, batch, levels, false).back().coords);
}

}  // namespace
}  // namespace subdiv::test
