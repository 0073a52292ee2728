#pragma once
// Reading the fields of a JSON file biotrack wrote itself (a tuning checkpoint, a campaign part
// manifest) when the file may have been edited or damaged: every field is checked for its type,
// size and range, and a bad one is an InputError "FILE: FIELD: expected ..., found ..." (never
// the JSON library's own text, never an out-of-range index later on).

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace biotrack {

class JsonFields {
 public:
  /// `value` is the object (or array) read; `file` and `path` ("evaluations[3]") name it.
  JsonFields(const nlohmann::json& value, std::string file, std::string path = "");

  /// The child `key` of an object (InputError when this is not an object or the key is missing).
  JsonFields Get(const std::string& key) const;
  /// The element i of an array.
  JsonFields At(size_t i) const;

  /// A finite number.
  double Number() const;
  /// A whole number in [0, max].
  std::uint64_t Count(std::uint64_t max) const;
  bool Bool() const;
  std::string String() const;
  /// An array; `size` >= 0 asks for exactly that many elements.
  size_t ArraySize(long size = -1, size_t max = 100000000) const;
  /// An array of finite numbers, of exactly `size` elements when size >= 0.
  std::vector<double> Numbers(long size = -1) const;
  std::vector<std::string> Strings() const;

  [[noreturn]] void Fail(const std::string& what) const;
  const std::string& path() const { return path_; }

 private:
  const nlohmann::json& v_;
  std::string file_, path_;
};

/// Parses a JSON file's text; InputError "FILE: not valid JSON (line L, column C): ..." otherwise.
nlohmann::json ParseJsonFile(const std::string& text, const std::string& file);

/// A number as biotrack writes it into JSON: null where it is not finite (JSON has no NaN or
/// infinity; a reader takes null for "none" or "not computed").
inline nlohmann::json FiniteOrNull(double x) {
  if (std::isfinite(x)) return x;
  return nullptr;
}

/// How a message names a JSON value: 'text', 12.5, "a list of 3", "an object", "nothing".
std::string DescribeJson(const nlohmann::json& j);

}  // namespace biotrack
