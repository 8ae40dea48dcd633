// SPDX-License-Identifier: GPL-3.0-or-later
// A numeric CSV table as demcal writes them (sweep.csv, points.csv, series.csv): a header line of
// column names, then one line of numbers per row (nan allowed; a cell that is not a number, such as
// a design name, is kept as text). Read back to redraw a finished run's pictures and reports.
#pragma once
#include <string>
#include <vector>

namespace demcal::io {

struct CsvTable {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;       // NaN where a cell is text
  std::vector<std::vector<std::string>> text;  // every cell as written
  // Index of a column; InputError naming the file when it is absent.
  std::size_t column(const std::string& name) const;
  bool has(const std::string& name) const;
  double at(std::size_t row, const std::string& name) const { return rows[row][column(name)]; }
};

// The shortest text that reads back as exactly v (std::to_chars): tables that are read back
// (--redraw) hold their numbers to the last bit; "nan" and "inf" for the non-finite.
std::string exact(double v);

// InputError naming the file (and the line) when it is missing, empty or has a row of the wrong
// length. Lines starting with '#' are comments.
CsvTable read_csv_table(const std::string& path);

}  // namespace demcal::io
