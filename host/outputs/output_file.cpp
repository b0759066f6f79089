#include "outputs/output_file.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cli/host_error.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace fs = std::filesystem;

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
// long (PATH_MAX is 4096).
int track_temp(const fs::path& path) {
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

// Set once at start (use_named_temporary_files), before any output is opened.
bool g_named_temp = false;

// The descriptor a name stands for: /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N.
std::optional<int> descriptor_name(const std::string& path) {
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (path.rfind(prefix, 0) != 0 || path.size() == prefix.size()) continue;
    const std::string digits = path.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    return std::stoi(digits);
  }
  return std::nullopt;
}

// `path` with its symbolic links followed to the file they name (which may not exist yet).
fs::path resolve_links(const std::string& given) {
  fs::path path(given);
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
    std::error_code ec;
    const fs::path next = fs::read_symlink(path, ec);
    if (ec) return path;
    path = next.is_absolute() ? next : path.parent_path() / next;
  }
  throw InputError("-o " + given + ": too many levels of symbolic links");
}

// A descriptor open for writing on a device, FIFO or socket.
int open_stream(const std::string& path) {
  if (const std::optional<int> fd = descriptor_name(path)) {
    const int copy = ::fcntl(*fd, F_DUPFD_CLOEXEC, 0);
    if (copy < 0)
      throw InputError("-o " + path + ": descriptor " + std::to_string(*fd) +
                       " is not open: " + std::strerror(errno));
    return copy;
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd >= 0) return fd;
  const int error = errno;
  struct stat st {};
  if (error == ENXIO && ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) {
    // A Unix socket cannot be opened, only connected to.
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (path.size() < sizeof address.sun_path) {
      std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
      const int sock = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      if (sock >= 0 &&
          ::connect(sock, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0)
        return sock;
      const int connect_error = errno;
      if (sock >= 0) ::close(sock);
      throw InputError("-o " + path +
                       ": cannot connect to the socket: " + std::strerror(connect_error));
    }
  }
  throw InputError("-o " + path + ": cannot open it for writing: " + std::strerror(error));
}

// A fresh name for a temporary file in `folder`, hidden and named after the target.
fs::path temporary_name(const fs::path& folder, const fs::path& target) {
  static std::mt19937_64 random(std::random_device{}());
  static const char* const letters =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::string suffix(6, 'x');
  for (char& ch : suffix) ch = letters[random() % 62];
  return folder / ("." + target.filename().string() + ".tmp-" + suffix);
}

}  // namespace

void use_named_temporary_files(bool always) { g_named_temp = always; }

void install_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

TargetKind target_kind(const std::string& path) {
  if (path == "-") return TargetKind::Stdout;
  if (path.empty() || !fs::path(path).has_filename())
    throw InputError("-o " + path + ": expected a file name (or - for stdout)");
  if (descriptor_name(path)) return TargetKind::Stream;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return TargetKind::File;  // new (or a dangling link)
  if (S_ISDIR(st.st_mode)) throw InputError("-o " + path + ": is a folder; expected a file name");
  return S_ISREG(st.st_mode) ? TargetKind::File : TargetKind::Stream;
}

void check_not_an_input(const std::vector<std::string>& outputs,
                        const std::vector<InputFile>& inputs) {
  for (const std::string& output : outputs) {
    struct stat out {};
    if (output == "-" || ::stat(output.c_str(), &out) != 0 || S_ISCHR(out.st_mode)) continue;
    for (const InputFile& input : inputs) {
      struct stat in {};
      if (::stat(input.path.c_str(), &in) != 0) continue;
      if (in.st_dev == out.st_dev && in.st_ino == out.st_ino)
        throw InputError("-o " + output + ": is the same file as " + input.what + " (" +
                         input.path.string() + "); choose another output");
    }
  }
}

OutputFile::OutputFile(const std::string& path) : path_(path), kind_(target_kind(path)) {
  if (kind_ == TargetKind::Stdout) {
    stream_ = stdout;
    return;
  }
  if (kind_ == TargetKind::Stream) {
    const int fd = open_stream(path);
    stream_ = ::fdopen(fd, "wb");
    if (!stream_) {
      ::close(fd);
      throw RunTimeError("-o " + path + ": cannot open it for writing: " + std::strerror(errno));
    }
  } else {
    target_ = resolve_links(path);
    open_temporary();
  }
  static_cast<void>(std::setvbuf(stream_, nullptr, _IOFBF, 1 << 16));
}

void OutputFile::open_temporary() {
  const fs::path folder = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
  const auto cannot_create = [&](int error) {
    return InputError("-o " + path_ + ": cannot create a file in " + folder.string() + ": " +
                      std::strerror(error));
  };
  int fd = -1;
  if (!g_named_temp) {
    // Unnamed: nothing to clean up after SIGKILL or a power cut. The mode follows the umask.
    fd = ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL)
      throw cannot_create(errno);
    if (fd >= 0) {
      unnamed_fd_ = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
      if (unnamed_fd_ < 0) {
        const int error = errno;
        ::close(fd);
        throw RunTimeError("-o " + path_ + ": " + std::strerror(error));
      }
    }
  }
  if (fd < 0) {
    // The filesystem has no O_TMPFILE: a named hidden file, removed on failure and on signals.
    std::string pattern = (folder / ("." + target_.filename().string() + ".tmp-XXXXXX")).string();
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    int error = 0;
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
          throw RunTimeError("-o " + path_ + ": more than " + std::to_string(kMaxOpenOutputs) +
                             " output files open at once");
        }
        temp_ = name.data();
      }
    }
    if (fd < 0) throw cannot_create(error);
    // mkstemp makes the file 0600; give it the permissions a plain fopen would have.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  stream_ = ::fdopen(fd, "wb");
  if (!stream_) {
    const int error = errno;
    ::close(fd);
    discard();
    throw RunTimeError("-o " + path_ + ": cannot open the temporary file: " + std::strerror(error));
  }
}

OutputFile::~OutputFile() {
  if (!committed_) discard();
}

void OutputFile::discard() noexcept {
  if (kind_ == TargetKind::Stdout) return;
  if (stream_) std::fclose(stream_);
  stream_ = nullptr;
  if (unnamed_fd_ >= 0) ::close(unnamed_fd_);  // the unnamed file goes with its last descriptor
  unnamed_fd_ = -1;
  if (!temp_.empty()) {
    const SignalBlock blocked;
    ::unlink(temp_.c_str());
    untrack_temp(slot_);
    temp_.clear();
  }
}

void OutputFile::close_stream() {
  if (kind_ == TargetKind::Stdout) {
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

void OutputFile::put_in_place() {
  const auto fail = [&](int error) {
    return RunTimeError("cannot put the finished output in place at " + target_.string() + ": " +
                        std::strerror(error));
  };
  if (unnamed_fd_ < 0) {  // the named temporary file
    if (std::rename(temp_.c_str(), target_.c_str()) != 0) throw fail(errno);
    untrack_temp(slot_);
    temp_.clear();
    return;
  }
  const std::string self = "/proc/self/fd/" + std::to_string(unnamed_fd_);
  const auto link_to = [&](const fs::path& name) {
    if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) return 0;
    if (errno != ENOENT) return errno;  // without /proc, AT_EMPTY_PATH (needs privilege)
    return ::linkat(unnamed_fd_, "", AT_FDCWD, name.c_str(), AT_EMPTY_PATH) == 0 ? 0 : errno;
  };
  // A new name is linked in directly; an existing file is replaced by a rename, atomically.
  int error = link_to(target_);
  if (error == EEXIST) {
    const fs::path folder = target_.parent_path().empty() ? fs::path(".") : target_.parent_path();
    for (int attempt = 0; attempt < 100 && error == EEXIST; ++attempt) {
      temp_ = temporary_name(folder, target_);
      error = link_to(temp_);
    }
    if (error == 0) {
      slot_ = track_temp(temp_);
      if (std::rename(temp_.c_str(), target_.c_str()) != 0) error = errno;
      if (error != 0) ::unlink(temp_.c_str());
      untrack_temp(slot_);
    }
    temp_.clear();
  }
  if (error != 0) throw fail(error);
  ::close(unnamed_fd_);
  unnamed_fd_ = -1;
}

void OutputFile::commit() { commit_all({this}); }

void OutputFile::commit_all(std::span<OutputFile* const> files) {
  try {
    for (OutputFile* file : files) file->close_stream();
  } catch (...) {
    for (OutputFile* file : files) file->discard();
    throw;
  }
  const SignalBlock blocked;  // all in place, or none: a signal waits until they are done
  std::vector<OutputFile*> placed;
  for (OutputFile* file : files) {
    if (file->kind_ != TargetKind::File) {
      file->committed_ = true;
      continue;
    }
    try {
      file->put_in_place();
    } catch (const Error& e) {
      for (OutputFile* done : placed) ::unlink(done->target_.c_str());
      for (OutputFile* other : files)
        if (!other->committed_) other->discard();
      throw RunTimeError(std::string(e.what()) +
                         (placed.empty() ? "" : " (its companion files were removed)"));
    }
    file->committed_ = true;
    placed.push_back(file);
  }
}

}  // namespace subdiv::host
