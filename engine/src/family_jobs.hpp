// The jobs of one family on one backend, written once for every family (family.hpp): the
// checks, the kernel choice, the decision to hold a job whole or to stream it (made from the
// plans before anything runs), and the summary of a job planned without running it.
#pragma once

#include <cstdint>
#include <memory>

#include "family/family.hpp"
#include "process_memory.hpp"
#include "refine_backend.hpp"
#include "subdiv/stream.hpp"
#include "subdiv/summary.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

template <typename F>
class FamilyJobs {
 public:
  using Scheme = typename F::Scheme;
  using Batch = typename F::Batch;

  explicit FamilyJobs(RefineBackend& backend) : backend_(backend) {}

  // InputError for a job no backend can run: its levels, scheme or batch.
  void check(const Scheme& scheme, const Batch& batch, const RefineOptions& options) const;

  // Every level asked for, held whole; a job too large for the device at once is streamed into
  // one batch when that fits in memory. `timing` gets the device run's (left alone on the CPU).
  typename F::Result refine(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                            RunTiming& timing);
  // The last level to `sink`, in chunks that fit the memory limit. `held`: what the caller holds
  // besides (a result being collected).
  StreamReport stream(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                      ResultSink& sink, std::uint64_t held = 0);
  // Set up to run, `repeated`ly (Refiner::prepare, where fusion pays for its compile) or once.
  struct Prepared {
    std::unique_ptr<PreparedRun> run;
    std::uint64_t device_bytes = 0;
  };
  Prepared prepare(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                   bool repeated);
  JobSummary summarize(const Scheme& scheme, const Batch& batch, const RefineOptions& options);

 private:
  Kernels kernels(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                  std::uint64_t held, bool streamed) const;
  PlanLimits limits(const RefineOptions& options, std::uint64_t may_hold = ~std::uint64_t{0}) const;
  KernelChoice whole_choice(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                            bool repeated) const;

  RefineBackend& backend_;
};

}  // namespace subdiv
