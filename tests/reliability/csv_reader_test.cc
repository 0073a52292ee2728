// The CSV reader's dialect (io/csv.h), cell by cell: what it accepts, what it reads each cell
// as, and the line each error names. Every noise log, model log and reference path goes through
// it, so these are the rules a user's file meets.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "biotrack/core/error.h"
#include "biotrack/io/csv.h"

namespace biotrack {
namespace {

// The message of the InputError that parsing `text` throws ("" when it parses).
std::string ErrorOf(const std::string& text, const std::vector<std::string>& required,
                    const std::vector<std::string>& gappy = {}) {
  try {
    ParseCsv(text, "f.csv", required, gappy);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvReader, ReadsTheDialectItDocuments) {
  // A byte order mark, CRLF line ends, a comment, a blank line, blanks around cells, a leading
  // '+', a column that may be missing (an empty cell and nan), and a last line without '\n'.
  const std::string text =
      "\xEF\xBB\xBF"
      "t, a ,b\r\n"
      "# a comment\r\n"
      "0, +1.5 ,\r\n"
      "\r\n"
      "  \t \n"
      "0.5,-2e-3,nan\n"
      "1,3,4.25";
  const CsvTable t = ParseCsv(text, "f.csv", {"t", "a"}, {"b"});
  ASSERT_EQ(t.header, (std::vector<std::string>{"t", "a", "b"}));
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.lines, (std::vector<int>{3, 6, 7}));  // the file's own line numbers
  EXPECT_EQ(t.Column("t", "f.csv"), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(t.Column("a", "f.csv"), (std::vector<double>{1.5, -2e-3, 3.0}));
  const std::vector<double>& b = t.Column("b", "f.csv");
  EXPECT_TRUE(std::isnan(b[0]) && std::isnan(b[1]));
  EXPECT_EQ(b[2], 4.25);
  // A trailing comma is one more, empty, cell: the row has as many cells as the header.
  const CsvTable u = ParseCsv("x,y,\n1,2,\n", "f.csv", {"x"});
  ASSERT_EQ(u.header.size(), 3u);
  EXPECT_EQ(u.Column("y", "f.csv"), (std::vector<double>{2.0}));
  EXPECT_TRUE(std::isnan(u.columns[2][0]));
}

TEST(CsvReader, ErrorsNameTheLineAndTheColumn) {
  EXPECT_EQ(ErrorOf("t,a\n0,1\n1,x\n", {"t", "a"}),
            "f.csv:3: column 'a': expected a finite number, found 'x'");
  EXPECT_EQ(ErrorOf("t,a\n0,1\n\n1,inf\n", {"t", "a"}),
            "f.csv:4: column 'a': expected a finite number, found 'inf'");
  EXPECT_EQ(ErrorOf("t,a\n0,1,2\n", {"t"}),
            "f.csv:2: expected 2 cells (as in the header), found 3");
  EXPECT_EQ(ErrorOf("t,a\n0,1\n", {"t", "v"}), "f.csv:1: missing column 'v'; the header has: t,a");
  EXPECT_EQ(ErrorOf("t,a,t\n", {"t"}),
            "f.csv:1: column 't' appears twice in the header (columns 1 and 3); expected each "
            "name once");
  EXPECT_EQ(ErrorOf("t,b\n0,oops\n", {"t"}, {"b"}),
            "f.csv:2: column 'b': expected a finite number, or an empty cell or nan for a row "
            "without a reading, found 'oops'");
  EXPECT_EQ(ErrorOf("t,a\n0,1\n1,\x01\n", {"t"}),
            "f.csv:3: binary data (control byte 1); expected a CSV text file");
  EXPECT_EQ(ErrorOf("# only a comment\n\n", {"t"}),
            "f.csv: empty; expected a header row and data rows");
  // A column neither required nor allowed gaps is read as NaN where it is not a number.
  EXPECT_EQ(ErrorOf("t,note\n0,abc\n", {"t"}), "");
}

// Rows of kCsvSplitBytes or more are read in two halves on two threads: the rows, their values and
// line numbers, and the first error, are those of reading it in turn.
TEST(CsvReader, ALargeFileReadsAsInTurn) {
  std::string text = "t,a\n";
  std::vector<int> expected_lines;
  int line = 1;
  const int rows = 300000;  // about 5 MB
  for (int k = 0; k < rows; ++k) {
    if (k % 1000 == 7) {  // a comment and a blank line now and then, on both halves
      text += "# note\n\n";
      line += 2;
    }
    text += std::to_string(k) + "," + std::to_string(0.5 * k) + "\r\n";
    expected_lines.push_back(++line);
  }
  ASSERT_GE(text.size(), kCsvSplitBytes + 100000);  // the two-halves path, by a margin
  const CsvTable t = ParseCsv(text, "f.csv", {"t", "a"});
  ASSERT_EQ(t.rows(), static_cast<size_t>(rows));
  EXPECT_EQ(t.lines, expected_lines);
  const std::vector<double>& tc = t.Column("t", "f.csv");
  const std::vector<double>& ac = t.Column("a", "f.csv");
  for (int k = 0; k < rows; k += 997) {
    EXPECT_EQ(tc[static_cast<size_t>(k)], k);
    EXPECT_EQ(ac[static_cast<size_t>(k)], 0.5 * k);
  }
  EXPECT_EQ(tc.back(), rows - 1);
  // One bad cell in the second half, then one in each half: the first in the file is named.
  auto bad_at = [&](std::string s, int row) {
    const std::string good = std::to_string(row) + "," + std::to_string(0.5 * row) + "\r\n";
    const size_t at = s.find("\n" + good);
    s.replace(at + 1, good.size(), std::to_string(row) + ",x\r\n");
    return s;
  };
  const std::string tail_bad = bad_at(text, 250000);
  EXPECT_EQ(ErrorOf(tail_bad, {"t", "a"}), "f.csv:" + std::to_string(expected_lines[250000]) +
                                               ": column 'a': expected a finite number, found 'x'");
  EXPECT_EQ(ErrorOf(bad_at(tail_bad, 1000), {"t", "a"}),
            "f.csv:" + std::to_string(expected_lines[1000]) +
                ": column 'a': expected a finite number, found 'x'");
}

}  // namespace
}  // namespace biotrack
