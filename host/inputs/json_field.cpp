#include "inputs/json_field.hpp"

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

std::string number_text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

std::string quote_text(std::string_view text, std::size_t limit = 40) {
  std::string shown(text.substr(0, limit));
  if (text.size() > limit) shown += "...";
  return "\"" + one_line(shown) + "\"";
}

}  // namespace

namespace {

// Follows a parse down to where it fails: per open object the key being read, per open array
// the index of the element being read.
class PathTracker : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    open_.push_back({false, 0, {}});
    return true;
  }
  bool key(string_t& key) override {
    open_.back().key = key;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override {
    open_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    for (const Open& o : open_)
      path += o.array ? "[" + std::to_string(o.index) + "]" : (path.empty() ? "" : ".") + o.key;
    return false;
  }

  std::string path;  // set at the error

 private:
  struct Open {
    bool array;
    std::size_t index;  // arrays: elements read
    std::string key;    // objects: the last key
  };
  bool value() {
    if (!open_.empty() && open_.back().array) ++open_.back().index;
    return true;
  }
  bool close() {
    open_.pop_back();
    return value();
  }
  std::vector<Open> open_;
};

}  // namespace

std::string failing_path(std::string_view text) {
  PathTracker tracker;
  nlohmann::json::sax_parse(text.begin(), text.end(), &tracker);
  return tracker.path;
}

std::string one_line(std::string text) {
  for (char& ch : text)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = ' ';
  return text;
}

Field::Field(const nlohmann::json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {}

void Field::fail(const std::string& what) const {
  throw InputError(one_line(file_ + ": " + (path_.empty() ? "" : path_ + ": ") + what));
}

void Field::fail_expected(const std::string& expected) const {
  fail("expected " + expected + ", got " + describe());
}

std::string Field::child_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string Field::child_path(std::size_t index) const {
  return path_ + "[" + std::to_string(index) + "]";
}

std::string Field::describe() const {
  const nlohmann::json& v = *value_;
  switch (v.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::string:
      return "the string " + quote_text(v.get_ref<const std::string&>());
    case nlohmann::json::value_t::number_integer:
      return "the number " + std::to_string(v.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return "the number " + std::to_string(v.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return "the number " + number_text(v.get<double>());
    case nlohmann::json::value_t::array:
      return v.empty() ? "an empty array"
                       : "an array of " + std::to_string(v.size()) +
                             (v.size() == 1 ? " element" : " elements");
    case nlohmann::json::value_t::object:
      return "an object";
    default:
      return "a value of an unsupported type";
  }
}

void Field::expect_object(std::initializer_list<std::string_view> allowed,
                          const std::string& what) const {
  if (!value_->is_object()) fail_expected(what + " (a JSON object)");
  for (const auto& [key, child] : value_->items()) {
    bool known = false;
    for (std::string_view name : allowed) known = known || key == name;
    if (known) continue;
    std::string list;
    for (std::string_view name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
    Field(child, file_, child_path(key)).fail("unknown field in " + what + "; allowed: " + list);
  }
}

bool Field::has(std::string_view key) const { return value_->is_object() && value_->contains(key); }

Field Field::member(std::string_view key, const std::string& expected) const {
  if (!has(key)) Field(*value_, file_, child_path(key)).fail("missing; expected " + expected);
  return Field(value_->at(std::string(key)), file_, child_path(key));
}

std::optional<Field> Field::optional_member(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return Field(value_->at(std::string(key)), file_, child_path(key));
}

std::size_t Field::expect_array(const std::string& expected, std::size_t min_size) const {
  if (!value_->is_array() || value_->size() < min_size) fail_expected(expected);
  return value_->size();
}

Field Field::operator[](std::size_t index) const {
  return Field(value_->at(index), file_, child_path(index));
}

double Field::number() const {
  if (!value_->is_number()) fail_expected("a number");
  const double x = value_->get<double>();
  if (!std::isfinite(x)) fail("expected a finite number, got " + number_text(x));
  return x;
}

int Field::integer(int min, int max) const {
  const std::string expected =
      "an integer from " + std::to_string(min) + " to " + std::to_string(max);
  if (value_->is_number_integer()) {
    const bool is_unsigned = value_->is_number_unsigned();
    const std::int64_t x = is_unsigned ? static_cast<std::int64_t>(std::min<std::uint64_t>(
                                             value_->get<std::uint64_t>(), INT64_MAX))
                                       : value_->get<std::int64_t>();
    if (x >= min && x <= max) return static_cast<int>(x);
  }
  fail_expected(expected);
}

bool Field::boolean() const {
  if (!value_->is_boolean()) fail_expected("true or false");
  return value_->get<bool>();
}

std::string Field::string() const {
  if (!value_->is_string()) fail_expected("a string");
  return value_->get<std::string>();
}

}  // namespace subdiv::host
