#pragma once
// The one table writer of the reports: columns with headers and number formats, rows of cells,
// written as Markdown (for .md reports and stdout), CSV (for .csv files) or aligned plain text
// (terminal tables). Text around the tables (titles, notes) stays with the caller.
#include <concepts>
#include <functional>
#include <string>
#include <vector>

namespace birdseye::report {

enum class Align { kLeft, kRight };

// One column. format is a printf conversion of one double ("%.1f", "%.9g"); it formats the
// column's number cells; text and whole-number cells print as they are.
struct Column {
  std::string header;           // as printed in every form
  std::string format = "%.9g";  // of number cells; "%.9g" prints as an ostream with precision(9)
  Align align = Align::kRight;  // in ToText
  int width = 0;                // least width in ToText, characters (wider cells widen the column)
};

// One cell: text as given, a whole number (decimal), or a number formatted by its column.
class Cell {
 public:
  Cell(std::string text) : text_(std::move(text)) {}
  Cell(const char* text) : text_(text) {}
  template <std::integral T>
    requires(!std::same_as<T, bool>)
  Cell(T value) : text_(std::to_string(value)) {}
  Cell(double value) : number_(true), value_(value) {}
  // The cell as printed in a column of that format.
  std::string Text(const std::string& format) const;

 private:
  std::string text_;
  bool number_ = false;
  double value_ = 0;
};

class Table {
 public:
  explicit Table(std::vector<Column> columns);
  // One row, a cell per column (a different count is a programming error: aborts).
  void AddRow(const std::vector<Cell>& cells);
  size_t rows() const { return rows_.size(); }

  // "| h1 | h2 |\n|---|---|\n| a | b |\n"; '|' inside a cell is escaped as "\|".
  std::string ToMarkdown() const;
  // "h1,h2\na,b\n"; a cell holding ',', '"' or a line break is quoted (RFC 4180).
  std::string ToCsv() const;
  // Columns padded to their widest cell (at least Column::width) and joined by one space; the
  // last column is not padded when left-aligned, so lines carry no trailing blanks.
  std::string ToText() const;

 private:
  // The header's and every row's cells through line, appending to one string.
  std::string EveryLine(const std::function<void(const std::vector<std::string>&, std::string*)>& line) const;
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;  // formatted cells
};

// printf into a std::string.
std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace birdseye::report
