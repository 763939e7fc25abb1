#include "engine/io/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace armscye {
namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) {
    return {};
  }
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(trim(std::string_view(line).substr(start, comma - start)));
    if (comma == std::string::npos) {
      break;
    }
    start = comma + 1;
  }
  return cells;
}

std::string where(const std::string& path, int line) {
  return path + ":" + std::to_string(line) + ": ";
}

}  // namespace

int CsvTable::columnIndex(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

int CsvTable::requireColumn(std::string_view name) const {
  const int i = columnIndex(name);
  if (i < 0) {
    std::string header;
    for (const auto& c : columns) {
      header += (header.empty() ? "" : ",") + c;
    }
    throw InputError(where(path, 1) + "missing column '" + std::string(name) + "' (header is '" +
                     header + "')");
  }
  return i;
}

CsvTable readCsv(const std::string& path, const std::vector<std::string>& required_columns) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot open file for reading");
  }
  CsvTable t;
  t.path = path;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) {
      continue;
    }
    auto cells = splitCells(line);
    if (!have_header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty()) {
          throw InputError(where(path, line_no) + "header column " + std::to_string(i + 1) +
                           " is empty");
        }
        for (std::size_t j = 0; j < i; ++j) {
          if (cells[j] == cells[i]) {
            throw InputError(where(path, line_no) + "header names column '" + cells[i] + "' twice");
          }
        }
      }
      t.columns = std::move(cells);
      have_header = true;
      continue;
    }
    if (cells.size() != t.columns.size()) {
      throw InputError(where(path, line_no) + "expected " + std::to_string(t.columns.size()) +
                       " cells as in the header, got " + std::to_string(cells.size()));
    }
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& c = cells[i];
      double v = 0.0;
      const char* end = c.data() + c.size();
      const auto res = std::from_chars(c.data(), end, v);
      if (c.empty() || res.ec != std::errc() || res.ptr != end || !std::isfinite(v)) {
        throw InputError(where(path, line_no) + "column '" + t.columns[i] +
                         "': expected a finite number, got '" + c + "'");
      }
      row[i] = v;
    }
    t.rows.push_back(std::move(row));
    t.lines.push_back(line_no);
  }
  if (!have_header) {
    throw InputError(path + ": empty file, expected a header row");
  }
  for (const auto& name : required_columns) {
    t.requireColumn(name);
  }
  return t;
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) {
    std::filesystem::create_directories(target.parent_path());
  }
  // Hidden temporary beside the target (a rename within one file system is atomic). A killed
  // writer leaves it behind; ".NAME.tmp" matches no result's name, extension or shell glob, and
  // the next write of the same target replaces it.
  std::string tmp_name = ".";  // appended piecewise: "." + string trips GCC 12's -Wrestrict
  tmp_name += target.filename().string();
  tmp_name += ".tmp";
  const std::filesystem::path tmp_path = target.parent_path() / tmp_name;
  const std::string tmp = tmp_path.string();
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error(tmp + ": cannot open file for writing");
    }
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp_path, ec);
      throw std::runtime_error(tmp + ": write failed");
    }
  }
  std::filesystem::rename(tmp_path, target, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp_path, ec);
    throw std::runtime_error(path + ": cannot rename " + tmp + " into place: " + why);
  }
}

void writeCsvAtomic(const std::string& path, const std::vector<std::string>& columns,
                    const std::vector<std::vector<double>>& rows) {
  std::string s;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    s += (i ? "," : "") + columns[i];
  }
  s += '\n';
  char buf[32];
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) {
        s += ',';
      }
      // shortest representation that round-trips
      const auto res = std::to_chars(buf, buf + sizeof(buf), row[i]);
      s.append(buf, res.ptr);
    }
    s += '\n';
  }
  writeFileAtomic(path, s);
}

std::string csvNumber(double value) {
  if (!std::isfinite(value))
    return "";  // no number (an interval of one trial): an empty cell, as pandas reads NaN
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

void writeTextCsvAtomic(const std::string& path, const std::vector<std::string>& columns,
                        const std::vector<std::vector<std::string>>& rows) {
  const auto cell = [](const std::string& c) {
    if (c.find_first_of(",\"\n\r") == std::string::npos)
      return c;
    std::string q = "\"";
    for (const char ch : c)
      q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  std::string s;
  const auto append_row = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i)
        s += ',';
      s += cell(row[i]);
    }
    s += '\n';
  };
  append_row(columns);
  for (const auto& row : rows)
    append_row(row);
  writeFileAtomic(path, s);
}

}  // namespace armscye
