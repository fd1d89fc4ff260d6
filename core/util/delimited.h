#pragma once
// The one reader of line-oriented text files (CSV, TUM, positions, detection models, JSON
// lines): comment and blank lines skipped, an optional header row recognised, cells split on
// ',' or whitespace, and every row keeping its line number so that errors name FILE: line N.
#include <string>
#include <vector>

namespace birdseye::util {

// How a line is cut into cells.
enum class Split {
  kAuto,        // on ',' when the line holds one, else on runs of whitespace
  kComma,       // on every ',' (empty cells kept: "a,,b," has 4); cells trimmed of spaces and tabs
  kWhitespace,  // on runs of spaces and tabs
  kNone,        // the whole line is one cell (JSON lines)
};

struct DelimitedOptions {
  Split split = Split::kAuto;  // how cells are cut
  char comment = '#';          // a line whose first non-blank character is this is skipped ('\0': none)
  int header_column = -1;      // the first data row is a header when its cell at this index (0-based)
                               // is missing or not a number (-1: no header row)

  // False with *why when header_column is below -1 or the comment character is a blank or a
  // line end (it would swallow data lines).
  bool Check(std::string* why) const;
};

// One data row: its cells and where it came from.
struct DelimitedRow {
  int line = 0;                    // 1-based line number in the file
  std::string text;                // the line, without a trailing '\r'
  std::vector<std::string> cells;  // as split by DelimitedOptions::split
  // "line N" for ConfigError's field.
  std::string Where() const;
};

struct DelimitedFile {
  std::string path;
  std::vector<std::string> header;  // the header row's cells; empty when there was none
  int header_line = 0;              // its line number (0: none)
  std::vector<DelimitedRow> rows;   // data rows in file order
};

// Reads path; throws util::ConfigError "PATH: WHAT not found or unreadable" when it cannot be
// opened (what names the kind of file, e.g. "trajectory file"), std::invalid_argument when
// options fail Check.
DelimitedFile ReadDelimited(const std::string& path, const DelimitedOptions& options, const std::string& what = "file");

// As ReadDelimited, from a file's text already in memory; path only names it (DelimitedFile::path).
// Never throws.
DelimitedFile ParseDelimited(const std::string& text, const DelimitedOptions& options, const std::string& path);

// Splits one line as ReadDelimited does.
std::vector<std::string> SplitLine(const std::string& line, Split split);

// The whole of text as a finite number (leading and trailing blanks refused); false otherwise.
bool ParseNumber(const std::string& text, double* value);

// Cell `index` of row as a finite number; throws util::ConfigError "PATH: line N column NAME:
// expected a number, got 'TEXT'" (column names the cell as the file's format does).
double NumberCell(const DelimitedFile& file, const DelimitedRow& row, size_t index, const std::string& column);

}  // namespace birdseye::util
