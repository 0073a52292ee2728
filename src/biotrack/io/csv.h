#pragma once
// A strict reader for numeric CSV files with a header row (reference paths, noise logs).
// Errors are InputErrors naming the file, the line and the column.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace biotrack {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[j][i]: row i of column j
  std::vector<int> lines;                    ///< the file line of each row (1-based)
  size_t rows() const { return lines.size(); }
  /// Index of a column by name, or -1.
  int Find(const std::string& name) const;
  /// The column named `name`; InputError naming the file and the missing column otherwise.
  const std::vector<double>& Column(const std::string& name, const std::string& file) const;
};

/// ParseCsv reads the rows after the header in two halves on two threads when they are this
/// many bytes or more (the result and every message are those of reading in turn).
inline constexpr size_t kCsvSplitBytes = size_t{4} << 20;

/// Reads a CSV whose header contains every name in `required` (extra columns are kept).
/// Every cell of a required column must be a finite number.
CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& required,
                 const std::vector<std::string>& may_be_missing = {});

/// The same from text already in memory; `file` names it in messages. A column in
/// `may_be_missing` (one that need not be in the header either) holds finite numbers or, for a
/// row without a reading, an empty cell or `nan` (read as NaN); anything else is refused.
CsvTable ParseCsv(const std::string& text, const std::string& file,
                  const std::vector<std::string>& required,
                  const std::vector<std::string>& may_be_missing = {});

/// Appends x as the shortest text that reads back to the same double (std::to_chars; nan for
/// NaN): the number format of every CSV biotrack writes.
void AppendCsvNumber(std::string* out, double x);

/// The largest time UniformStep takes for seconds: 1e11 s is the year 5138, while Unix time in
/// milliseconds is 1.7e12 (and in seconds 1.7e9).
inline constexpr double kLargestSecondsStamp = 1e11;

/// Checks that `t` is in seconds (no value beyond kLargestSecondsStamp: the message names the
/// likely unit) and uniformly spaced (relative 1e-6), and returns the step. `step_hint` is
/// appended to the message of a step that is not uniform (what a gap means in this file).
double UniformStep(const CsvTable& table, const std::vector<double>& t, const std::string& file,
                   const std::string& step_hint = "");

}  // namespace biotrack
