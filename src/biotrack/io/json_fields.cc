#include "biotrack/io/internal/json_fields.h"

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "biotrack/core/error.h"

namespace biotrack {

std::string DescribeJson(const nlohmann::json& j) {
  if (j.is_null()) return "nothing (null)";
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return "the string '" + s + "'";
  }
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_number()) return j.dump();
  if (j.is_array()) return "a list of " + std::to_string(j.size());
  if (j.is_object()) return "an object";
  return "an unreadable value";
}

nlohmann::json ParseJsonFile(const std::string& text, const std::string& file) {
  // nlohmann keeps the last of a repeated key silently: refuse it, naming the key's path. One
  // frame per open object or array: the keys seen in it, and the path it sits at.
  struct Frame {
    bool object = false;
    std::set<std::string> keys;
    std::string path, last;
  };
  std::vector<Frame> stack;
  // Beyond this depth keys are not tracked (no biotrack file nests so deep, and the readers
  // refuse such nesting by name): the paths would grow as the square of the depth.
  constexpr size_t kTrackedDepth = 64;
  size_t untracked = 0;
  const auto callback = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    auto here = [&]() {
      if (stack.empty()) return std::string();
      const Frame& f = stack.back();
      return f.path + (f.object ? f.last : std::string("[]"));
    };
    if (event == Event::object_start || event == Event::array_start) {
      if (untracked > 0 || stack.size() >= kTrackedDepth) {
        ++untracked;
        return true;
      }
      Frame f;
      f.object = event == Event::object_start;
      const std::string at = here();
      f.path = at.empty() ? "" : at + ".";
      stack.push_back(std::move(f));
    } else if (event == Event::object_end || event == Event::array_end) {
      if (untracked > 0)
        --untracked;
      else if (!stack.empty())
        stack.pop_back();
    } else if (event == Event::key && untracked == 0 && !stack.empty()) {
      Frame& f = stack.back();
      const std::string key = parsed.get<std::string>();
      if (!f.keys.insert(key).second)
        throw InputError(file + ": " + f.path + key +
                         ": given twice in the same object; expected each key once");
      f.last = key;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, callback);
  } catch (const nlohmann::json::exception& e) {
    // The library's text starts with its own tag ("[json.exception.parse_error.101] "): keep
    // only what it says about the file.
    std::string what = e.what();
    const auto tag = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && tag != std::string::npos)
      what = what.substr(tag + 2);
    throw InputError(file + ": not valid JSON: " + what);
  }
}

JsonFields::JsonFields(const nlohmann::json& value, std::string file, std::string path)
    : v_(value), file_(std::move(file)), path_(std::move(path)) {}

void JsonFields::Fail(const std::string& what) const {
  throw InputError(file_ + ": " + (path_.empty() ? "" : path_ + ": ") + what);
}

JsonFields JsonFields::Get(const std::string& key) const {
  const std::string p = path_.empty() ? key : path_ + "." + key;
  if (!v_.is_object())
    Fail("expected an object with the field '" + key + "', found " + DescribeJson(v_));
  const auto it = v_.find(key);
  if (it == v_.end()) throw InputError(file_ + ": " + p + ": missing (expected this field)");
  return JsonFields(*it, file_, p);
}

JsonFields JsonFields::At(size_t i) const {
  BIOTRACK_CHECK(v_.is_array() && i < v_.size());
  return JsonFields(v_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

double JsonFields::Number() const {
  if (!v_.is_number()) Fail("expected a number, found " + DescribeJson(v_));
  const double x = v_.get<double>();
  if (!std::isfinite(x)) Fail("expected a finite number, found " + DescribeJson(v_));
  return x;
}

std::uint64_t JsonFields::Count(std::uint64_t max) const {
  if (!v_.is_number_integer() ||
      (v_.is_number_integer() && !v_.is_number_unsigned() && v_.get<std::int64_t>() < 0))
    Fail("expected a whole number >= 0, found " + DescribeJson(v_));
  const std::uint64_t n = v_.get<std::uint64_t>();
  if (n > max)
    Fail("expected a whole number <= " + std::to_string(max) + ", found " + std::to_string(n));
  return n;
}

bool JsonFields::Bool() const {
  if (!v_.is_boolean()) Fail("expected true or false, found " + DescribeJson(v_));
  return v_.get<bool>();
}

std::string JsonFields::String() const {
  if (!v_.is_string()) Fail("expected a string, found " + DescribeJson(v_));
  return v_.get<std::string>();
}

size_t JsonFields::ArraySize(long size, size_t max) const {
  if (!v_.is_array()) Fail("expected a list, found " + DescribeJson(v_));
  if (size >= 0 && v_.size() != static_cast<size_t>(size))
    Fail("expected a list of " + std::to_string(size) + ", found a list of " +
         std::to_string(v_.size()));
  if (v_.size() > max)
    Fail("expected at most " + std::to_string(max) + " entries, found " +
         std::to_string(v_.size()));
  return v_.size();
}

std::vector<double> JsonFields::Numbers(long size) const {
  const size_t n = ArraySize(size);
  std::vector<double> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(At(i).Number());
  return out;
}

std::vector<std::string> JsonFields::Strings() const {
  const size_t n = ArraySize();
  std::vector<std::string> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(At(i).String());
  return out;
}

}  // namespace biotrack
