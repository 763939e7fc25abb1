// Numeric CSV tables with errors that name the file, the line and the column.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/errors.hpp"

namespace armscye {

/// A CSV file with a header row and finite numeric cells.
struct CsvTable {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;  ///< 1-based file line of each row

  /// Index of a column, -1 when absent.
  int columnIndex(std::string_view name) const;
  /// Index of a column; throws InputError naming the file and the missing column.
  int requireColumn(std::string_view name) const;
};

/// Reads `path`. Every cell must be a finite number (no NaN, no inf); every row must have as many
/// cells as the header; `required_columns` must all be present. Blank lines are skipped.
CsvTable readCsv(const std::string& path, const std::vector<std::string>& required_columns = {});

/// Writes a table with full precision (round-trips doubles) via a temporary file and a rename,
/// so a killed run never leaves a truncated file.
void writeCsvAtomic(const std::string& path, const std::vector<std::string>& columns,
                    const std::vector<std::vector<double>>& rows);

/// A number as a CSV cell: the shortest text that round-trips the double; NaN or an infinity
/// (no number) is an empty cell.
std::string csvNumber(double value);

/// Writes a table of text cells (names, numbers from csvNumber, empty for "none") the same way;
/// a cell holding a comma, a quote or a line break is quoted.
void writeTextCsvAtomic(const std::string& path, const std::vector<std::string>& columns,
                        const std::vector<std::vector<std::string>>& rows);

/// Writes `content` to `path` through a temporary file (".NAME.tmp" in the same folder) and a
/// rename, so `path` only ever holds a complete content. Throws std::runtime_error naming the
/// file when it cannot be written.
void writeFileAtomic(const std::string& path, const std::string& content);

}  // namespace armscye
