#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <vector>

#include "host_error.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

// The temporary file the signal handler must remove. Only async-signal-safe state: a fixed
// buffer and a flag that is cleared while the buffer changes.
char g_temp_path[4096];
volatile std::sig_atomic_t g_temp_active = 0;

extern "C" void on_signal(int signal) {
  if (g_temp_active) ::unlink(g_temp_path);
  ::_exit(128 + signal);
}

void set_active_temp(const std::filesystem::path& path) {
  g_temp_active = 0;
  const std::string text = path.string();
  if (text.size() >= sizeof g_temp_path) return;  // too long to track; mkstemp limits it anyway
  std::memcpy(g_temp_path, text.c_str(), text.size() + 1);
  g_temp_active = 1;
}

void clear_active_temp() { g_temp_active = 0; }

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
  // Block the signals while the file appears and is registered, so none can slip in between.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  ::sigprocmask(SIG_BLOCK, &block, &old);
  const int fd = ::mkstemp(name.data());
  const int error = errno;
  if (fd >= 0) {
    temp_ = name.data();
    set_active_temp(temp_);
  }
  ::sigprocmask(SIG_SETMASK, &old, nullptr);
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
    ::unlink(temp_.c_str());
    clear_active_temp();
    temp_.clear();
  }
}

void OutputFile::commit() {
  if (to_stdout_) {
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw RunTimeError("writing to stdout failed: " + std::string(std::strerror(errno)));
    committed_ = true;
    return;
  }
  const bool write_failed = std::fflush(stream_) != 0 || std::ferror(stream_);
  const int error = errno;
  const bool close_failed = std::fclose(stream_) != 0;
  stream_ = nullptr;
  if (write_failed || close_failed) {
    discard();
    throw RunTimeError("writing " + path_ + " failed: " + std::strerror(error));
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int rename_error = errno;
    discard();
    throw RunTimeError("cannot rename the finished output to " + path_ + ": " +
                       std::strerror(rename_error));
  }
  clear_active_temp();
  temp_.clear();
  committed_ = true;
}

}  // namespace subdiv::host
