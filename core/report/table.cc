#include "core/report/table.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

namespace birdseye::report {

std::string Format(const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out(n > 0 ? n : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, again);
  va_end(again);
  return out;
}

std::string Cell::Text(const std::string& format) const {
  if (!number_) return text_;
  char buf[128];
  std::snprintf(buf, sizeof(buf), format.c_str(), value_);
  return buf;
}

Table::Table(std::vector<Column> columns) : columns_(std::move(columns)) {}

void Table::AddRow(const std::vector<Cell>& cells) {
  if (cells.size() != columns_.size()) {
    std::fprintf(stderr, "report::Table: a row of %zu cells in a table of %zu columns\n", cells.size(), columns_.size());
    std::abort();
  }
  std::vector<std::string> row;
  row.reserve(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) row.push_back(cells[i].Text(columns_[i].format));
  rows_.push_back(std::move(row));
}

namespace {
std::string MarkdownCell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string CsvCell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}
}  // namespace

std::string Table::ToMarkdown() const {
  std::string s = "|";
  for (const auto& c : columns_) {
    s += ' ';
    s += MarkdownCell(c.header);
    s += " |";
  }
  s += "\n|";
  for (size_t i = 0; i < columns_.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& row : rows_) {
    s += "|";
    for (const auto& cell : row) {
      s += ' ';
      s += MarkdownCell(cell);
      s += " |";
    }
    s += "\n";
  }
  return s;
}

std::string Table::EveryLine(const std::function<void(const std::vector<std::string>&, std::string*)>& line) const {
  std::vector<std::string> header;
  for (const auto& c : columns_) header.push_back(c.header);
  std::string s;
  line(header, &s);
  for (const auto& row : rows_) line(row, &s);
  return s;
}

std::string Table::ToCsv() const {
  return EveryLine([](const std::vector<std::string>& cells, std::string* s) {
    for (size_t i = 0; i < cells.size(); ++i) {
      if (i) *s += ',';
      *s += CsvCell(cells[i]);
    }
    *s += "\n";
  });
}

std::string Table::ToText() const {
  std::vector<size_t> width;
  for (const auto& c : columns_) width.push_back(std::max<size_t>(std::max(0, c.width), c.header.size()));
  for (const auto& row : rows_) {
    for (size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  }
  return EveryLine([&](const std::vector<std::string>& cells, std::string* s) {
    for (size_t i = 0; i < cells.size(); ++i) {
      if (i) *s += ' ';
      const size_t pad = width[i] - cells[i].size();
      const bool last = i + 1 == cells.size();
      if (columns_[i].align == Align::kRight) s->append(pad, ' ');
      *s += cells[i];
      if (columns_[i].align == Align::kLeft && !last) s->append(pad, ' ');
    }
    *s += "\n";
  });
}

}  // namespace birdseye::report
