#include "cli/progress.hpp"

#include <unistd.h>

namespace subdiv::host {

namespace {

// "1.23e+08" style counts are hard to read; "123.4 M" is not.
std::string count(double n) {
  char text[32];
  if (n >= 1e9)
    std::snprintf(text, sizeof text, "%.2f G", n / 1e9);
  else if (n >= 1e6)
    std::snprintf(text, sizeof text, "%.1f M", n / 1e6);
  else if (n >= 1e3)
    std::snprintf(text, sizeof text, "%.1f k", n / 1e3);
  else
    std::snprintf(text, sizeof text, "%.0f", n);
  return text;
}

}  // namespace

Progress::Progress(std::FILE* out, bool enabled, double after_s)
    : out_(out), enabled_(enabled), after_s_(after_s) {
  start_ = std::chrono::steady_clock::now();
  last_draw_ = start_ - std::chrono::seconds(1);  // the first line may come at once
}

Progress::~Progress() { finish(); }

bool Progress::wanted(bool quiet, bool output_on_stdout) {
  // CSV on stdout to the same terminal would interleave with the line.
  if (output_on_stdout && ::isatty(STDOUT_FILENO) == 1) return false;
  return !quiet && ::isatty(STDERR_FILENO) == 1;
}

void Progress::start(std::uint64_t total_points) {
  std::lock_guard lock(mutex_);
  total_ = total_points;
  start_ = std::chrono::steady_clock::now();
}

void Progress::advance(std::uint64_t points) {
  std::lock_guard lock(mutex_);
  points_ += points;
  draw();
}

void Progress::chunk_done(std::uint64_t done, std::uint64_t total) {
  std::lock_guard lock(mutex_);
  chunks_done_ = done;
  chunks_ = total;
  // At most ten times a second, however small the chunks; but the last chunk is always shown,
  // so that the last line reads "100%  chunk N/N", not the one before.
  draw(done == total && total > 0);
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (!shown_) return;
  std::fputs("\r\033[K", out_);  // back to the line's start, erase it
  std::fflush(out_);
  shown_ = false;
  enabled_ = false;
}

void Progress::draw(bool last) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < after_s_) return;
  if (!last && std::chrono::duration<double>(now - last_draw_).count() < 0.1) return;
  last_draw_ = now;
  const double rate = elapsed > 0 ? static_cast<double>(points_) / elapsed : 0;
  const double fraction =
      total_ > 0 ? static_cast<double>(points_) / static_cast<double>(total_) : 1;
  char left[32] = "?";
  if (rate > 0)
    std::snprintf(left, sizeof left, "%.0f s", static_cast<double>(total_ - points_) / rate);
  std::fprintf(
      out_, "\r\033[Ksubdiv: %3.0f%%  chunk %llu/%llu  %s of %s points  %s points/s  %s left",
      100 * fraction, static_cast<unsigned long long>(chunks_done_),
      static_cast<unsigned long long>(chunks_), count(static_cast<double>(points_)).c_str(),
      count(static_cast<double>(total_)).c_str(), count(rate).c_str(), left);
  std::fflush(out_);
  shown_ = true;
}

void ProgressSink::begin(const ResultLayout& layout) {
  dim_ = layout.dim;
  progress_.start(layout.points);
  target_.begin(layout);
}

void ProgressSink::write(std::span<const double> coords) {
  target_.write(coords);
  progress_.advance(coords.size() / static_cast<std::size_t>(dim_));
}

void ProgressSink::chunk_done(std::uint64_t done, std::uint64_t total) {
  target_.chunk_done(done, total);
  progress_.chunk_done(done, total);
}

}  // namespace subdiv::host
