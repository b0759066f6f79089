// A JSON value together with the file it came from and its field path ("curves[3].points[7]"),
// so that every error names exactly what was wrong and where.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace subdiv::host {

class Field {
 public:
  Field(const nlohmann::json& value, std::string file, std::string path = {});

  const nlohmann::json& json() const { return *value_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  // Throws InputError "FILE: PATH: what" (or "FILE: what" at the top level).
  [[noreturn]] void fail(const std::string& what) const;
  // "expected EXPECTED, got DESCRIPTION-OF-THIS-VALUE".
  [[noreturn]] void fail_expected(const std::string& expected) const;

  // The path of a child, for messages about a field that is absent.
  std::string child_path(std::string_view key) const;
  std::string child_path(std::size_t index) const;

  // An object whose keys are all in `allowed`; otherwise fails naming the first unknown key and
  // listing the allowed ones. `what` describes the object for messages ("a curve").
  void expect_object(std::initializer_list<std::string_view> allowed,
                     const std::string& what) const;
  bool has(std::string_view key) const;
  // A required member: fails "PATH.key: missing; expected EXPECTED" when absent.
  Field member(std::string_view key, const std::string& expected) const;
  std::optional<Field> optional_member(std::string_view key) const;

  // An array of `min_size` or more elements (fails otherwise, saying `expected`).
  std::size_t expect_array(const std::string& expected, std::size_t min_size = 0) const;
  Field operator[](std::size_t index) const;

  double number() const;                // a finite number
  int integer(int min, int max) const;  // an integer in [min, max]
  bool boolean() const;
  std::string string() const;

  // "a string \"abc\"", "an array of 3 elements", "the number 2.5", "an object", "null".
  std::string describe() const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
};

// The field path ("curves[0].points[1][0]") of the value at which parsing `text` as JSON fails,
// for the errors nlohmann::json gives by byte offset only (a number beyond the range of double);
// empty when it fails at the top level or not at all.
std::string failing_path(std::string_view text);

// Text that fits on one line: control characters (newlines included) become spaces.
std::string one_line(std::string text);

}  // namespace subdiv::host
