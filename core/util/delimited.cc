#include "core/util/delimited.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/util/config_error.h"

namespace birdseye::util {

namespace {
bool Blank(char c) { return c == ' ' || c == '\t'; }

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && Blank(s[a])) ++a;
  while (b > a && Blank(s[b - 1])) --b;
  return s.substr(a, b - a);
}
}  // namespace

std::string DelimitedRow::Where() const { return "line " + std::to_string(line); }

std::vector<std::string> SplitLine(const std::string& line, Split split) {
  if (split == Split::kNone) return {line};
  if (split == Split::kAuto) split = line.find(',') != std::string::npos ? Split::kComma : Split::kWhitespace;
  std::vector<std::string> cells;
  if (split == Split::kComma) {
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      cells.push_back(Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return cells;
  }
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && Blank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !Blank(line[i])) ++i;
    if (i > start) cells.push_back(line.substr(start, i - start));
  }
  return cells;
}

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty() || Blank(text.front()) || Blank(text.back())) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool DelimitedOptions::Check(std::string* why) const {
  if (header_column < -1) return Reject(why, "header_column must be -1 (no header) or a column index >= 0, got " + std::to_string(header_column));
  if (comment == ' ' || comment == '\t' || comment == '\n' || comment == '\r') return Reject(why, "comment must not be a blank or a line end");
  return true;
}

namespace {
DelimitedFile ParseLines(std::istream& in, const DelimitedOptions& o, const std::string& path) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument("ReadDelimited: " + why);
  DelimitedFile f;
  f.path = path;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (o.comment != '\0' && line[first] == o.comment) continue;
    DelimitedRow row{n, line, SplitLine(line, o.split)};
    if (o.header_column >= 0 && f.rows.empty() && f.header_line == 0) {
      const auto c = static_cast<size_t>(o.header_column);
      double v = 0;
      if (c >= row.cells.size() || !ParseNumber(row.cells[c], &v)) {
        f.header = std::move(row.cells);
        f.header_line = n;
        continue;
      }
    }
    f.rows.push_back(std::move(row));
  }
  return f;
}
}  // namespace

DelimitedFile ReadDelimited(const std::string& path, const DelimitedOptions& o, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", what + " not found or unreadable");
  return ParseLines(in, o, path);
}

DelimitedFile ParseDelimited(const std::string& text, const DelimitedOptions& o, const std::string& path) {
  std::istringstream in(text);
  return ParseLines(in, o, path);
}

double NumberCell(const DelimitedFile& file, const DelimitedRow& row, size_t index, const std::string& column) {
  double v = 0;
  const std::string text = index < row.cells.size() ? row.cells[index] : "";
  if (!ParseNumber(text, &v)) throw ConfigError(file.path, row.Where() + " column " + column, "expected a number, got '" + text + "'");
  return v;
}

}  // namespace birdseye::util
