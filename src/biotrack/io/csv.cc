#include "biotrack/io/csv.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <string_view>
#include <system_error>
#include <thread>
#include <unordered_map>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"

namespace biotrack {

int CsvTable::Find(const std::string& name) const {
  for (size_t j = 0; j < header.size(); ++j)
    if (header[j] == name) return static_cast<int>(j);
  return -1;
}

const std::vector<double>& CsvTable::Column(const std::string& name,
                                            const std::string& file) const {
  const int j = Find(name);
  if (j < 0) throw InputError(file + ":1: missing column '" + name + "'");
  return columns[j];
}

namespace {
// The most columns a CSV header may have (a noise log has 6, a reference 3).
constexpr size_t kMaxCsvColumns = 10000;

// The cells of a line, each trimmed of blanks: one more than the line has commas (as
// std::getline on ',' reads them, a trailing comma giving an empty last cell). Views into line.
void SplitLine(std::string_view line, std::vector<std::string_view>* cells) {
  cells->clear();
  for (;;) {
    const size_t comma = line.find(',');
    std::string_view cell = line.substr(0, comma);
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    cells->push_back(b == std::string_view::npos ? std::string_view() : cell.substr(b, e - b + 1));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
}

// One line as std::getline reads it (a last line without '\n' included), without its '\r';
// advances rest past it.
std::string_view NextLine(std::string_view* rest) {
  const size_t nl = rest->find('\n');
  std::string_view line = rest->substr(0, nl);
  rest->remove_prefix(nl == std::string_view::npos ? rest->size() : nl + 1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

bool Skipped(std::string_view line) {  // blank, or a comment
  return line.find_first_not_of(" \t") == std::string_view::npos || line[0] == '#';
}

// What the data rows are read against.
struct CsvLayout {
  const std::string* file;
  const std::vector<std::string>* header;
  std::vector<char> required, gappy;  ///< per column
};

// The data rows in `text`, whose first line is the file's line `lineno` + 1, appended to columns
// and lines; an InputError names the first bad row.
// `stop`, when given, is checked at every line: set, the reading ends where it is (the other half
// has already failed, and its error is the one the file gives).
void ParseRows(std::string_view text, int lineno, const CsvLayout& layout,
               std::vector<std::vector<double>>* columns, std::vector<int>* lines,
               const std::atomic<bool>* stop = nullptr) {
  const std::string& file = *layout.file;
  const std::vector<std::string>& header = *layout.header;
  std::vector<std::string_view> cells;
  while (!text.empty()) {
    if (stop && stop->load(std::memory_order_relaxed)) return;
    const std::string_view line = NextLine(&text);
    ++lineno;
    if (Skipped(line)) continue;
    SplitLine(line, &cells);
    if (cells.size() != header.size())
      throw InputError(file + ":" + std::to_string(lineno) + ": expected " +
                       std::to_string(header.size()) + " cells (as in the header), found " +
                       std::to_string(cells.size()));
    for (size_t j = 0; j < cells.size(); ++j) {
      double x = NAN;
      const std::string_view c = cells[j];
      const char* b = c.data();
      const char* e = c.data() + c.size();
      if (b != e && *b == '+') ++b;
      auto [ptr, ec] = std::from_chars(b, e, x);
      const bool ok = !c.empty() && ec == std::errc() && ptr == e && std::isfinite(x);
      if (!ok && layout.required[j])
        throw InputError(file + ":" + std::to_string(lineno) + ": column '" + header[j] +
                         "': expected a finite number, found '" + std::string(c) + "'");
      if (!ok && layout.gappy[j] && !c.empty() && c != "nan" && c != "NaN" && c != "NAN")
        throw InputError(file + ":" + std::to_string(lineno) + ": column '" + header[j] +
                         "': expected a finite number, or an empty cell or nan for a row "
                         "without a reading, found '" +
                         std::string(c) + "'");
      (*columns)[j].push_back(ok ? x : NAN);
    }
    lines->push_back(lineno);
  }
}

// Room for `rows` rows (at most one a line of `text`, and a row of k cells takes at least k
// bytes: its commas and its newline), at most `budget` bytes of columns ahead of the rows
// themselves (a file of blank lines, or a wide header over short rows, is refused by its line
// before it would fill them).
void Reserve(std::string_view text, size_t rows, size_t budget,
             std::vector<std::vector<double>>* columns, std::vector<int>* lines) {
  const size_t cols = columns->size();
  rows = std::min({rows, text.size() / cols + 1, budget / (sizeof(double) * cols)});
  for (auto& c : *columns) c.reserve(rows);
  lines->reserve(rows);
}

// The byte of `text` that is a control character a CSV text does not hold (all but '\t', '\n',
// '\r'), or npos. Blocks of 4 KiB are tested without an early exit, so the loop vectorizes.
size_t FirstControlByte(std::string_view text) {
  constexpr size_t kBlock = 4096;
  auto bad = [](unsigned char c) { return c < 0x20 && c != '\n' && c != '\r' && c != '\t'; };
  for (size_t start = 0; start < text.size(); start += kBlock) {
    const size_t end = std::min(text.size(), start + kBlock);
    bool any = false;
    for (size_t i = start; i < end; ++i) any |= bad(static_cast<unsigned char>(text[i]));
    if (!any) continue;
    for (size_t i = start; i < end; ++i)
      if (bad(static_cast<unsigned char>(text[i]))) return i;
  }
  return std::string_view::npos;
}

}  // namespace

CsvTable ParseCsv(const std::string& text, const std::string& file,
                  const std::vector<std::string>& required,
                  const std::vector<std::string>& may_be_missing) {
  if (text.find('\0') != std::string::npos)
    throw InputError(file + ": binary data (a NUL byte); expected a CSV text file");
  if (const size_t at = FirstControlByte(text); at != std::string_view::npos) {
    const auto line = std::count(text.begin(), text.begin() + static_cast<long>(at), '\n') + 1;
    throw InputError(file + ":" + std::to_string(line) + ": binary data (control byte " +
                     std::to_string(static_cast<int>(static_cast<unsigned char>(text[at]))) +
                     "); expected a CSV text file");
  }
  CsvTable t;
  // A UTF-8 byte order mark (spreadsheet exports write one) is not part of the first column.
  std::string_view rest(text);
  if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);
  int lineno = 0;
  std::vector<std::string_view> cells;
  for (;;) {  // the header: the first line that is neither blank nor a comment
    if (rest.empty()) throw InputError(file + ": empty; expected a header row and data rows");
    const std::string_view line = NextLine(&rest);
    ++lineno;
    if (Skipped(line)) continue;
    SplitLine(line, &cells);
    break;
  }
  if (cells.size() > kMaxCsvColumns)
    throw InputError(file + ":" + std::to_string(lineno) + ": the header has " +
                     std::to_string(cells.size()) + " columns; the limit is " +
                     std::to_string(kMaxCsvColumns) + " (biotrack's files have a few dozen)");
  t.header.assign(cells.begin(), cells.end());
  t.columns.assign(cells.size(), {});
  std::unordered_map<std::string, size_t> first;  // name -> its first column
  for (size_t j = 0; j < t.header.size(); ++j) {
    if (t.header[j].empty()) continue;
    const auto [it, fresh] = first.emplace(t.header[j], j);
    if (!fresh)
      throw InputError(file + ":" + std::to_string(lineno) + ": column '" + t.header[j] +
                       "' appears twice in the header (columns " + std::to_string(it->second + 1) +
                       " and " + std::to_string(j + 1) + "); expected each name once");
  }
  for (const auto& r : required)
    if (t.Find(r) < 0) {
      std::string have;
      for (const auto& h : t.header) have += (have.empty() ? "" : ",") + h;
      if (have.size() > 200) have = have.substr(0, 197) + "...";
      throw InputError(file + ":" + std::to_string(lineno) + ": missing column '" + r +
                       "'; the header has: " + have);
    }
  CsvLayout layout{&file, &t.header, std::vector<char>(t.header.size(), 0),
                   std::vector<char>(t.header.size(), 0)};
  for (size_t j = 0; j < t.header.size(); ++j) {
    for (const auto& r : required) layout.required[j] = layout.required[j] || r == t.header[j];
    for (const auto& r : may_be_missing) layout.gappy[j] = layout.gappy[j] || r == t.header[j];
  }
  // Rows after the header of kCsvSplitBytes or more are read in two halves, split at a line
  // end, the second on another thread (an hour's 55 MB pose log read to its last row: 0.213 s ->
  // 0.179 s as a whole command). Each half stops at its first bad row, and the first half's
  // error comes first in the file, so the message is the one reading in turn gives; once the
  // first half has failed the second stops. 64 MiB of columns at most are reserved ahead.
  constexpr size_t kBudget = size_t{64} << 20;
  const size_t newlines = static_cast<size_t>(std::count(rest.begin(), rest.end(), '\n'));
  const size_t cut = rest.size() >= kCsvSplitBytes ? rest.find('\n', rest.size() / 2) : rest.npos;
  if (cut == std::string_view::npos || cut + 1 >= rest.size()) {
    Reserve(rest, newlines + 1, kBudget, &t.columns, &t.lines);
    ParseRows(rest, lineno, layout, &t.columns, &t.lines);
    return t;
  }
  const std::string_view head = rest.substr(0, cut + 1), tail = rest.substr(cut + 1);
  const size_t head_lines = static_cast<size_t>(std::count(head.begin(), head.end(), '\n'));
  // The first half's columns have room for the whole file's rows (the second's are appended),
  // within half the budget; the second half's within the other half.
  Reserve(rest, newlines + 1, kBudget / 2, &t.columns, &t.lines);
  std::vector<std::vector<double>> tail_columns(t.header.size());
  std::vector<int> tail_lines;
  std::exception_ptr tail_failure;
  std::atomic<bool> head_failed{false};
  auto read_tail = [&] {
    try {
      Reserve(tail, newlines - head_lines + 1, kBudget / 2, &tail_columns, &tail_lines);
      ParseRows(tail, lineno + static_cast<int>(head_lines), layout, &tail_columns, &tail_lines,
                &head_failed);
    } catch (...) {
      tail_failure = std::current_exception();
    }
  };
  std::thread other;
  try {
    other = std::thread(read_tail);
  } catch (const std::system_error&) {  // no second thread: the halves in turn
  }
  try {
    ParseRows(head, lineno, layout, &t.columns, &t.lines);
  } catch (...) {
    head_failed = true;
    if (other.joinable()) other.join();
    throw;  // the first half's error comes first in the file
  }
  if (other.joinable())
    other.join();
  else
    read_tail();
  if (tail_failure) std::rethrow_exception(tail_failure);
  for (size_t j = 0; j < t.columns.size(); ++j)
    t.columns[j].insert(t.columns[j].end(), tail_columns[j].begin(), tail_columns[j].end());
  t.lines.insert(t.lines.end(), tail_lines.begin(), tail_lines.end());
  return t;
}

CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& required,
                 const std::vector<std::string>& may_be_missing) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": no such file (or not a regular file)");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > (1u << 30))
    throw InputError(path + ": " + std::to_string(size) + " bytes is too large (limit 1 GiB)");
  return ParseCsv(ReadFile(path), path, required, may_be_missing);
}

void AppendCsvNumber(std::string* out, double x) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  out->append(buf, ptr);
}

double UniformStep(const CsvTable& table, const std::vector<double>& t, const std::string& file,
                   const std::string& step_hint) {
  if (t.size() < 2)
    throw InputError(file + ": expected at least two rows, found " + std::to_string(t.size()));
  const double h = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  if (!(h > 0) || !std::isfinite(h)) throw InputError(file + ": column 't' must increase");
  // Compare each step with the median step, so that the message names the odd row rather than
  // the first row that differs from a mean the odd row has shifted.
  std::vector<double> steps(t.size() - 1);
  for (size_t i = 1; i < t.size(); ++i) steps[i - 1] = t[i] - t[i - 1];
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double typical = steps[steps.size() / 2];
  auto text = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return std::string(buf);
  };
  // Stamps in milliseconds, microseconds or nanoseconds since 1970 (ROS stamps, most loggers)
  // read in seconds as dates past the year 5000: name the unit rather than let the fit blame
  // the robot for a time scale a thousand or more times off.
  const double t_max = std::max(std::abs(t.front()), std::abs(t.back()));
  if (t_max > kLargestSecondsStamp) {
    const char* unit = t_max > 1e17   ? "nanoseconds (divide the column by 1e9)"
                       : t_max > 1e14 ? "microseconds (divide the column by 1e6)"
                                      : "milliseconds (divide the column by 1e3)";
    throw InputError(file + ": column 't' reaches " + text(t_max) +
                     ", which as seconds is a date past the year 5000: times since 1970 in " +
                     unit + "? t must be in seconds (Unix seconds, 1.7e9, are fine)");
  }
  // A step is judged relative to the sample time, plus what the time values themselves can
  // resolve: a log stamped with Unix time (1.7e9 s) holds each stamp to ~2e-7 s, so its steps
  // of 0.01 s differ by a few 1e-7 s however uniform the clock was.
  const double resolution = 8 * std::numeric_limits<double>::epsilon() *
                            std::max(std::abs(t.front()), std::abs(t.back()));
  for (const double ref : {typical, h})  // the odd row first, then a drift off the mean
    for (size_t i = 1; i < t.size(); ++i)
      if (std::abs((t[i] - t[i - 1]) - ref) > 1e-6 * std::abs(ref) + resolution)
        throw InputError(file + ":" + std::to_string(table.lines[i]) +
                         ": column 't': expected a uniform sample time of " + text(typical) +
                         " s, found a step of " + text(t[i] - t[i - 1]) + " s" + step_hint);
  return h;
}

}  // namespace biotrack
