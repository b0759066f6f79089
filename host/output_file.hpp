// Atomic output files: written to a temporary file in the target folder and renamed into place
// only when complete, so a failed or interrupted run never leaves a partial file behind.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

namespace subdiv::host {

// Installs the SIGINT / SIGTERM handlers: they remove the temporary file of the output being
// written (if any) and exit with 128 + the signal number (130 / 143). Call once, early.
void install_signal_handlers();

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

 private:
  void discard() noexcept;

  std::string path_;
  std::filesystem::path temp_;
  std::FILE* stream_ = nullptr;
  bool to_stdout_ = false;
  bool committed_ = false;
};

}  // namespace subdiv::host
