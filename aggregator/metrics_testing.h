#pragma once
// For the metrics tests (unit, server and end-to-end): a parser of the Prometheus text
// exposition format (0.0.4) written from the format's rules, independent of the renderer in
// aggregator/metrics.cc, and a plain-socket HTTP/1.1 client for 127.0.0.1.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace birdseye::aggregator {

// One sample line: name{labels} value [timestamp].
struct ExpositionSample {
  std::string name;
  std::map<std::string, std::string> labels;  // values unescaped
  double value = 0;
  std::optional<int64_t> timestamp_ms;
  int line = 0;  // 1-based
};

struct ParsedExposition {
  std::map<std::string, std::string> types;  // family -> counter, gauge, histogram, summary, untyped
  std::map<std::string, std::string> helps;  // family -> docstring, unescaped
  std::vector<ExpositionSample> samples;     // in order
  // The family a sample belongs to: its name, or for NAME_bucket/_sum/_count the histogram or
  // summary NAME.
  std::string FamilyOf(const std::string& sample_name) const;
  // The value of the series name{labels} (labels exactly); nullopt when absent.
  std::optional<double> Value(const std::string& name, const std::map<std::string, std::string>& labels = {}) const;
  // The samples of one name.
  std::vector<ExpositionSample> Samples(const std::string& name) const;
};

// Parses text by the format's rules: lines end with \n (the last one too); a line is blank, a
// comment (`# HELP name docstring`, `# TYPE name type`, or any other `#` text) or a sample
// `name[{label="value",...}] value [timestamp]`, tokens separated by spaces or tabs. Names match
// [a-zA-Z_:][a-zA-Z0-9_:]*, label names [a-zA-Z_][a-zA-Z0-9_]* (not starting with __), label
// values escape only \\ \" \n, docstrings only \\ \n; a value is a float (NaN, +Inf, -Inf
// included), a timestamp an integer (ms). At most one HELP and one TYPE per family, both before
// its first sample; a family's lines form one group; no series (name and label set) twice; no
// label name twice in a sample. nullopt with *why naming the line and the broken rule.
std::optional<ParsedExposition> ParseExposition(std::string_view text, std::string* why);

struct HttpResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // names lower-cased, values trimmed
  std::string body;
};

// Sends `METHOD PATH HTTP/1.1` with Connection: close to 127.0.0.1:port and reads the answer
// to its end (timeout_ms per read); nullopt with *why when the connection or the answer fails.
std::optional<HttpResponse> HttpRequest(int port, const std::string& method, const std::string& path, std::string* why,
                                        int timeout_ms = 5000);

}  // namespace birdseye::aggregator
