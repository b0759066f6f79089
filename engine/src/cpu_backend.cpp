#include "cpu_backend.hpp"

#include <chrono>
#include <optional>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv {

namespace {

// A job on the reference: run() refines the levels the plan has, read() hands them out.
template <typename Scheme, typename Batch, typename Result, typename Refine>
class ReferenceRun : public PreparedRun {
 public:
  ReferenceRun(const Scheme& scheme, const Batch& input, int levels, bool all_levels, Refine refine)
      : scheme_(scheme), input_(input), levels_(levels), all_(all_levels), refine_(refine) {}

  RunTiming run() override {
    const auto start = std::chrono::steady_clock::now();
    result_.levels = refine_(scheme_, input_, levels_, all_);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return {ms, 0};
  }
  void read(CurveResult& result) const override { take(result); }
  void read(PieceResult& result) const override { take(result); }
  void read_last(CurveBatch& out) const override { take_last(out); }
  void read_last(PieceBatch& out) const override { take_last(out); }
  IndexedPieces indexed() const override {
    throw InputError("indexed: an indexed mesh on the CPU comes from Refiner::refine_indexed");
  }
  std::uint64_t device_bytes() const override { return 0; }

 private:
  template <typename Out>
  void take(Out& out) const {
    if constexpr (std::is_same_v<Out, Result>) out = std::move(result_);
  }
  template <typename Out>
  void take_last(Out& out) const {
    if constexpr (std::is_same_v<Out, Batch>) out = std::move(result_.levels.back());
  }

  const Scheme& scheme_;
  const Batch& input_;
  int levels_;
  bool all_;
  Refine refine_;
  mutable Result result_;  // handed out once, moved
};

template <typename Scheme, typename Batch, typename Result, typename Refine>
std::unique_ptr<PreparedRun> reference_run(const Scheme& scheme, const Batch& input, int levels,
                                           bool all_levels, Refine refine) {
  return std::make_unique<ReferenceRun<Scheme, Batch, Result, Refine>>(scheme, input, levels,
                                                                       all_levels, refine);
}

}  // namespace

std::unique_ptr<PreparedRun> CpuBackend::prepare(const MaskScheme& scheme,
                                                 std::shared_ptr<const MaskPlan> plan,
                                                 const CurveBatch& input, bool all_levels) {
  const int levels = static_cast<int>(plan->levels.size()) - 1;
  return reference_run<MaskScheme, CurveBatch, CurveResult>(
      scheme, input, levels, all_levels,
      [](const MaskScheme& s, const CurveBatch& b, int l, bool all) {
        return reference::refine_curves(s, b, l, all);
      });
}

std::unique_ptr<PreparedRun> CpuBackend::prepare(const IfsScheme& scheme,
                                                 std::shared_ptr<const IfsPlan> plan,
                                                 const PieceBatch& input, bool all_levels) {
  const int levels = static_cast<int>(plan->levels.size()) - 1;
  return reference_run<IfsScheme, PieceBatch, PieceResult>(
      scheme, input, levels, all_levels,
      [](const IfsScheme& s, const PieceBatch& b, int l, bool all) {
        return reference::refine_pieces(s, b, l, all);
      });
}

}  // namespace subdiv
