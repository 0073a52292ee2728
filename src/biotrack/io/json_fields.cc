#include "biotrack/io/json_fields.h"

#include <cmath>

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
  try {
    return nlohmann::json::parse(text);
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
