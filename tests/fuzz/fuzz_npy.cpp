// libFuzzer harness: the .npy reader, as each of its roles (points, offsets, closed flags,
// pieces). The input is the whole file; it goes into a memfd, which the reader opens by its
// /proc/self/fd path as a regular file. Bad files must end in InputError; anything else is a
// finding.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "inputs/npy_reader.hpp"
#include "subdiv/error.hpp"

namespace {

// One memfd for the whole run, rewritten for each input.
int memfd() {
  static const int fd = [] {
    const int f = ::memfd_create("fuzz.npy", 0);
    if (f < 0) std::abort();
    return f;
  }();
  return fd;
}

template <typename Read>
void expect_input_error_or_success(Read read) {
  try {
    read();
  } catch (const subdiv::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = memfd();
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
    std::abort();
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  using namespace subdiv::host;
  expect_input_error_or_success([&] { read_points(path, "p.npy"); });
  expect_input_error_or_success([&] { read_offsets(path, "o.npy"); });
  expect_input_error_or_success([&] { read_flags(path, "c.npy"); });
  expect_input_error_or_success([&] { read_pieces(path, "r.npy"); });
  return 0;
}
