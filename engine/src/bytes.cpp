#include "subdiv/bytes.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

const char* const kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};

// The largest unit that leaves `value` under 1024 (EiB at most), `value` divided down to it.
int unit_of(double& value) {
  int unit = 0;
  while (value >= 1024 && unit < 6) {
    value /= 1024;
    ++unit;
  }
  return unit;
}

}  // namespace

std::uint64_t parse_size(const std::string& text, const std::string& what) {
  const auto bad = [&] {
    return InputError(what + ": expected a size such as 1048576, 512K, 64M or 2G (powers of " +
                      "1024), got '" + text + "'");
  };
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto [next, error] = std::from_chars(begin, end, value);
  if (error != std::errc() || next == begin || !std::isfinite(value) || value <= 0) throw bad();
  std::string suffix(next, end);
  for (char& ch : suffix) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (suffix.size() >= 2 && suffix.substr(suffix.size() - 2) == "IB")
    suffix.resize(suffix.size() - 2);
  else if (suffix.size() >= 2 && suffix.back() == 'B')
    suffix.pop_back();
  double scale = 1;
  if (suffix.empty() || suffix == "B")
    scale = 1;
  else if (suffix == "K")
    scale = 1024.0;
  else if (suffix == "M")
    scale = 1024.0 * 1024;
  else if (suffix == "G")
    scale = 1024.0 * 1024 * 1024;
  else if (suffix == "T")
    scale = 1024.0 * 1024 * 1024 * 1024;
  else
    throw bad();
  const double bytes = std::floor(value * scale);
  if (bytes < 1 || bytes >= 0x1p64) throw bad();  // 2^64: the first size a uint64 cannot hold
  return saturating_u64(bytes);
}

std::string format_bytes(std::uint64_t bytes) {
  double value = static_cast<double>(bytes);
  const int unit = unit_of(value);
  char text[32];
  if (unit == 0)
    std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
  else
    std::snprintf(text, sizeof text, "%.1f %s", value, kUnits[unit]);
  return text;
}

std::string format_size(double bytes) {
  double value = bytes;
  const int unit = unit_of(value);
  char text[64];
  if (unit == 0)
    std::snprintf(text, sizeof text, "%.0f B", value);
  else if (value >= 1024)
    std::snprintf(text, sizeof text, "%.3g %s", value, kUnits[unit]);
  else
    std::snprintf(text, sizeof text, "%.*f %s", value < 10 ? 2 : 1, value, kUnits[unit]);
  return text;
}

}  // namespace subdiv
