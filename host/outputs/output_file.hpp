// Output files that never destroy what is not theirs. A regular file (or a new name) is written
// to an unnamed temporary file in the target's folder (O_TMPFILE; a named hidden one where the
// filesystem has none) and put in place only when complete, so a failed, interrupted or killed
// run leaves no partial file. A symlink is followed: its target is replaced and the link stays.
// A device, FIFO or socket (/dev/null, /dev/stdout, a process substitution's /dev/fd/N) is
// written straight into: there is nothing to replace.
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include "inputs/input_file.hpp"

namespace subdiv::host {

// Installs the SIGINT / SIGTERM handlers: they remove the named temporary files of every output
// being written and exit with 128 + the signal number (130 / 143). Call once, early. The handler
// tracks up to kMaxOpenOutputs temporary files at once (an output of several files, such as
// .npy curves or raw with its sidecar, holds one per file); opening more throws RunTimeError.
void install_signal_handlers();
inline constexpr int kMaxOpenOutputs = 8;

// `always`: every temporary file is the named hidden one, even where O_TMPFILE works
// (HostSettings::named_temp, SUBDIV_NAMED_TEMP=1, for the tests of that fallback). Call once at
// start, before any output is opened; until then (and in programs that never call it) it is
// off.
void use_named_temporary_files(bool always);

// What an output path names, found without opening it (opening a FIFO would wait for a reader).
enum class TargetKind {
  Stdout,  // "-"
  File,    // a regular file, a new name, or a symlink to either: replaced atomically
  Stream,  // a character or block device, a FIFO or a socket: written straight into
};
// Throws InputError for an empty name or a folder.
TargetKind target_kind(const std::string& path);

// Throws InputError naming both when an output path is the same file as an input (same device
// and inode, links resolved). Character devices (/dev/null as input and output) are allowed.
void check_not_an_input(const std::vector<std::string>& outputs,
                        const std::vector<InputFile>& inputs);

class OutputFile {
 public:
  // "-" writes to stdout; a device, FIFO or socket is opened and written straight into;
  // anything else gets a temporary file next to the (link-resolved) target (InputError when the
  // folder does not exist or is not writable).
  explicit OutputFile(const std::string& path);
  ~OutputFile();  // discards the temporary file unless commit() succeeded
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* stream() const { return stream_; }
  bool is_stdout() const { return kind_ == TargetKind::Stdout; }
  TargetKind kind() const { return kind_; }
  const std::string& path() const { return path_; }
  // Flushes, closes and puts the finished file in place; throws on any write error.
  void commit();

  // Commits the files of one output together, in the order given (put the main file last):
  // first every file is flushed and closed, and if any write failed, all are discarded and
  // nothing is put in place; then each is put in place in order, with SIGINT and SIGTERM held
  // back so that a signal cannot stop this half way (it takes effect right after). If one
  // fails, the targets already replaced in this call are removed (so no file stays without its
  // companions; an older version of them is gone all the same) and the rest discarded.
  static void commit_all(std::span<OutputFile* const> files);
  static void commit_all(std::initializer_list<OutputFile*> files) {
    commit_all(std::span<OutputFile* const>(files.begin(), files.size()));
  }

 private:
  void open_temporary();
  void discard() noexcept;
  void close_stream();  // flushes and closes; discards and throws on a write error
  void put_in_place();  // links or renames the finished temporary file to target_

  std::string path_;              // as given, for messages
  std::filesystem::path target_;  // the file replaced: path_ with its links resolved
  TargetKind kind_ = TargetKind::File;
  std::FILE* stream_ = nullptr;
  int unnamed_fd_ = -1;         // O_TMPFILE: a descriptor kept to link the file in at the end
  std::filesystem::path temp_;  // the named temporary file (fallback), while it exists
  bool committed_ = false;
  int slot_ = -1;  // the signal handler's slot of the temporary path
};

}  // namespace subdiv::host
