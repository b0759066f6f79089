// A progress line on stderr for long jobs: chunks done, points written, points per second and
// the time left. It appears only when enabled (stderr is a terminal and --quiet is not given)
// and the job has run for a while (1 s; SUBDIV_PROGRESS_AFTER, read into HostSettings,
// overrides that for tests), is redrawn at most ten times a second, and is erased at the end.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

#include "subdiv/refine.hpp"

namespace subdiv::host {

class Progress {
 public:
  // `enabled` false: never prints. `after_s`: the seconds before the first line may appear
  // (HostSettings::progress_after_s).
  Progress(std::FILE* out, bool enabled, double after_s);
  ~Progress();  // erases the line if one is shown
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void start(std::uint64_t total_points);
  void advance(std::uint64_t points);
  void chunk_done(std::uint64_t done, std::uint64_t total);
  // Erases the line (if shown).
  void finish();

  // Whether a progress line belongs on stderr: a terminal, not --quiet, and not an output
  // going to stdout on a terminal.
  static bool wanted(bool quiet, bool output_on_stdout);

 private:
  // Redraws if enabled, past the delay and 0.1 s after the last (`last`: whatever the time).
  void draw(bool last = false);

  std::FILE* out_;
  bool enabled_;
  double after_s_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::uint64_t total_ = 0, points_ = 0, chunks_done_ = 0, chunks_ = 0;
  bool shown_ = false;
};

// Passes a stream on to `target` and reports its progress.
class ProgressSink : public ResultSink {
 public:
  ProgressSink(ResultSink& target, Progress& progress) : target_(target), progress_(progress) {}
  void begin(const ResultLayout& layout) override;
  void write(std::span<const double> coords) override;
  void chunk_done(std::uint64_t done, std::uint64_t total) override;

 private:
  ResultSink& target_;
  Progress& progress_;
  int dim_ = 1;
};

}  // namespace subdiv::host
