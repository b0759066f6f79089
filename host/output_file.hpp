// Atomic output files: written to a temporary file in the target folder and renamed into place
// only when complete, so a failed or interrupted run never leaves a partial file behind.
#pragma once

#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>

namespace subdiv::host {

// Installs the SIGINT / SIGTERM handlers: they remove the temporary files of every output being
// written and exit with 128 + the signal number (130 / 143). Call once, early. The handler
// tracks up to kMaxOpenOutputs temporary files at once (an output of several files, such as
// .npy curves or raw with its sidecar, holds one per file); opening more throws RunTimeError.
void install_signal_handlers();
inline constexpr int kMaxOpenOutputs = 8;

class OutputFile;

class OutputFile {
 public:
  // "-" writes to stdout; anything else creates a temporary file next to `path` (throws
  // InputError when the folder does not exist or is not writable).
  explicit OutputFile(const std::string& path);
  ~OutputFile();  // removes the temporary file unless commit() succeeded
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* stream() const { return stream_; }
  bool is_stdout() const { return to_stdout_; }
  const std::string& path() const { return path_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  // Flushes, closes and renames the temporary file to the target; throws on any write error.
  void commit();

  // Commits the files of one output together, in the order given (put the main file last):
  // first every file is flushed and closed, and if any write failed, all are discarded and
  // nothing is renamed; then the temporary files are renamed into place in order, with SIGINT
  // and SIGTERM held back so that a signal cannot stop the renames half way (it takes effect
  // right after). If a rename fails, the targets already renamed in this call are removed (so
  // no file stays without its companions; an older version of them is gone all the same) and
  // the rest discarded, then it throws.
  static void commit_all(std::span<OutputFile* const> files);
  static void commit_all(std::initializer_list<OutputFile*> files) {
    commit_all(std::span<OutputFile* const>(files.begin(), files.size()));
  }

 private:
  void discard() noexcept;
  void close_stream();  // flushes and closes; discards and throws on a write error

  std::string path_;
  std::filesystem::path temp_;
  std::FILE* stream_ = nullptr;
  bool to_stdout_ = false;
  bool committed_ = false;
  int slot_ = -1;  // the signal handler's slot of the temporary path
};

}  // namespace subdiv::host
