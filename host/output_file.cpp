#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>
#include <vector>

#include "host_error.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

// The temporary files the signal handler must remove: a fixed table of paths, each with a flag
// that is set only while its path is complete (async-signal-safe state only). Slots change
// only with SIGINT and SIGTERM blocked, so the handler never sees one half written.
struct TempSlot {
  char path[4096];
  volatile std::sig_atomic_t active;
};
TempSlot g_temps[kMaxOpenOutputs];

extern "C" void on_signal(int signal) {
  for (TempSlot& slot : g_temps)
    if (slot.active) ::unlink(slot.path);
  ::_exit(128 + signal);
}

// Blocks SIGINT and SIGTERM for its lifetime (a pending one is delivered when it ends).
class SignalBlock {
 public:
  SignalBlock() {
    sigset_t block;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    ::sigprocmask(SIG_BLOCK, &block, &old_);
  }
  ~SignalBlock() { ::sigprocmask(SIG_SETMASK, &old_, nullptr); }
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t old_;
};

// A free slot for `path` (call with the signals blocked); -1 when none is free or it is too
// long (mkstemp's paths fit: PATH_MAX is 4096).
int track_temp(const std::filesystem::path& path) {
  const std::string text = path.string();
  if (text.size() >= sizeof g_temps[0].path) return -1;
  for (int i = 0; i < kMaxOpenOutputs; ++i) {
    if (g_temps[i].active) continue;
    std::memcpy(g_temps[i].path, text.c_str(), text.size() + 1);
    g_temps[i].active = 1;
    return i;
  }
  return -1;
}

void untrack_temp(int& slot) {
  if (slot >= 0) g_temps[slot].active = 0;
  slot = -1;
}

}  // namespace

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  if (path == "-") {
    to_stdout_ = true;
    stream_ = stdout;
    return;
  }
  const std::filesystem::path target(path);
  if (path.empty() || !target.has_filename())
    throw InputError("-o " + path + ": expected a file name (or - for stdout)");
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec))
    throw InputError("-o " + path + ": is a folder; expected a file name");
  const std::filesystem::path folder =
      target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  std::string pattern = (folder / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  int fd = -1, error = 0;
  {
    // Signals blocked while the file appears and is registered, so none can slip in between.
    const SignalBlock blocked;
    fd = ::mkstemp(name.data());
    error = errno;
    if (fd >= 0) {
      slot_ = track_temp(name.data());
      if (slot_ < 0) {
        ::unlink(name.data());
        ::close(fd);
        throw RunTimeError("-o " + path + ": more than " + std::to_string(kMaxOpenOutputs) +
                           " output files open at once");
      }
      temp_ = name.data();
    }
  }
  if (fd < 0)
    throw InputError("-o " + path + ": cannot create a file in " + folder.string() + ": " +
                     std::strerror(error));
  // mkstemp makes the file 0600; give it the permissions a plain fopen would have.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  stream_ = ::fdopen(fd, "wb");
  if (!stream_) {
    ::close(fd);
    discard();
    throw RunTimeError("-o " + path + ": cannot open the temporary file: " + std::strerror(errno));
  }
  static_cast<void>(std::setvbuf(stream_, nullptr, _IOFBF, 1 << 16));
}

OutputFile::~OutputFile() {
  if (!committed_) discard();
}

void OutputFile::discard() noexcept {
  if (to_stdout_) return;
  if (stream_) std::fclose(stream_);
  stream_ = nullptr;
  if (!temp_.empty()) {
    const SignalBlock blocked;
    ::unlink(temp_.c_str());
    untrack_temp(slot_);
    temp_.clear();
  }
}

void OutputFile::close_stream() {
  if (to_stdout_) {
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw RunTimeError("writing to stdout failed: " + std::string(std::strerror(errno)));
    return;
  }
  if (!stream_) return;
  const bool write_failed = std::fflush(stream_) != 0 || std::ferror(stream_);
  const int error = errno;
  const bool close_failed = std::fclose(stream_) != 0;
  stream_ = nullptr;
  if (write_failed || close_failed) {
    discard();
    throw RunTimeError("writing " + path_ + " failed: " + std::strerror(error));
  }
}

void OutputFile::commit() { commit_all({this}); }

void OutputFile::commit_all(std::span<OutputFile* const> files) {
  try {
    for (OutputFile* file : files) file->close_stream();
  } catch (...) {
    for (OutputFile* file : files) file->discard();
    throw;
  }
  const SignalBlock blocked;  // all renames, or none: a signal waits until they are done
  std::vector<OutputFile*> renamed;
  for (OutputFile* file : files) {
    if (file->to_stdout_) {
      file->committed_ = true;
      continue;
    }
    if (std::rename(file->temp_.c_str(), file->path_.c_str()) != 0) {
      const int rename_error = errno;
      for (OutputFile* done : renamed) ::unlink(done->path_.c_str());
      for (OutputFile* other : files)
        if (!other->committed_) other->discard();
      throw RunTimeError("cannot rename the finished output to " + file->path_ + ": " +
                         std::strerror(rename_error) +
                         (renamed.empty() ? "" : " (its companion files were removed)"));
    }
    untrack_temp(file->slot_);
    file->temp_.clear();
    file->committed_ = true;
    renamed.push_back(file);
  }
}

}  // namespace subdiv::host
