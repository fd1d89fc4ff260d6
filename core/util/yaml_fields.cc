#include "core/util/yaml_fields.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace birdseye::util {

YAML::Node LoadYamlFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ConfigError(path, "", "file not found");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path, "",
                      "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                          std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", std::string("cannot read YAML: ") + e.what());
  }
}

std::string FieldPath(const std::string& prefix, const std::string& key) { return prefix.empty() ? key : prefix + "." + key; }

double RequireNumber(const YAML::Node& node, const std::string& key, const Range& range, const std::string& file,
                     const std::string& field_prefix) {
  return CheckRange(Require<double>(node, key, file, field_prefix), range, file, FieldPath(field_prefix, key));
}

double OptionalNumber(const YAML::Node& node, const std::string& key, double fallback, const Range& range,
                      const std::string& file, const std::string& field_prefix) {
  if (!node.IsMap() || !node[key]) return fallback;
  return RequireNumber(node, key, range, file, field_prefix);
}

int64_t RequireInteger(const YAML::Node& node, const std::string& key, int64_t lo, int64_t hi, const std::string& file,
                       const std::string& field_prefix) {
  const std::string field = FieldPath(field_prefix, key);
  const std::string expected = "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
  if (!node.IsMap() || !node[key]) throw ConfigError(file, field, "missing required key");
  const YAML::Node value = node[key];
  int64_t v = 0;
  try {
    v = value.as<int64_t>();
  } catch (const YAML::Exception&) {
    throw ConfigError(file, field, expected + ", got '" + YAML::Dump(value).substr(0, 40) + "'");
  }
  if (v < lo || v > hi) throw ConfigError(file, field, expected + ", got " + std::to_string(v));
  return v;
}

int64_t OptionalInteger(const YAML::Node& node, const std::string& key, int64_t fallback, int64_t lo, int64_t hi,
                        const std::string& file, const std::string& field_prefix) {
  if (!node.IsMap() || !node[key]) return fallback;
  return RequireInteger(node, key, lo, hi, file, field_prefix);
}

std::vector<double> RequireNumbers(const YAML::Node& node, const std::string& key, size_t count, const Range& range,
                                   const std::string& file, const std::string& field_prefix) {
  const std::string field = FieldPath(field_prefix, key);
  const auto v = Require<std::vector<double>>(node, key, file, field_prefix);
  if (count && v.size() != count) {
    throw ConfigError(file, field, "expected " + std::to_string(count) + " numbers, got " + std::to_string(v.size()));
  }
  for (size_t i = 0; i < v.size(); ++i) CheckRange(v[i], range, file, field + "[" + std::to_string(i) + "]");
  return v;
}

std::string RequireName(const YAML::Node& node, const std::string& key, size_t max_length, const std::string& file,
                        const std::string& field_prefix) {
  const std::string name = Require<std::string>(node, key, file, field_prefix);
  const std::string field = FieldPath(field_prefix, key);
  if (name.empty() || name.size() > max_length) {
    throw ConfigError(file, field, "expected a name of 1.." + std::to_string(max_length) + " characters, got " + std::to_string(name.size()));
  }
  for (const unsigned char c : name) {
    if (c < 0x20 || c == 0x7f) throw ConfigError(file, field, "expected a name without control characters");
  }
  return name;
}

std::string OptionalName(const YAML::Node& node, const std::string& key, const std::string& fallback, size_t max_length,
                         const std::string& file, const std::string& field_prefix) {
  if (!node.IsMap() || !node[key]) return fallback;
  return RequireName(node, key, max_length, file, field_prefix);
}

namespace {
// Optimal string alignment distance, case-insensitive.
size_t EditDistance(std::string_view a, std::string_view b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  auto same = [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
  };
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1])) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::string KeyList(std::initializer_list<std::string_view> known) {
  std::string text;
  for (const auto k : known) text += (text.empty() ? "" : ", ") + std::string(k);
  return text;
}
}  // namespace

std::string NearestName(std::string_view name, const std::vector<std::string_view>& candidates) {
  if (name.size() > 200) return "";  // no quadratic work on a pasted blob
  const size_t limit = name.size() < 4 ? 1 : std::max<size_t>(2, name.size() / 3);
  std::string best;
  size_t best_distance = limit + 1;
  for (const auto c : candidates) {
    const size_t d = EditDistance(name, c);
    if (d < best_distance) {
      best_distance = d;
      best = std::string(c);
    }
  }
  return best;
}

void CheckKeys(const YAML::Node& node, std::initializer_list<std::string_view> known, const std::string& file,
               const std::string& field_prefix) {
  if (!node.IsMap()) {
    throw ConfigError(file, field_prefix, "expected a map with keys " + KeyList(known) + ", got '" + YAML::Dump(node).substr(0, 40) + "'");
  }
  std::vector<std::string> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) throw ConfigError(file, field_prefix, "a key is not a name: '" + YAML::Dump(kv.first).substr(0, 40) + "'");
    const std::string key = kv.first.Scalar();
    if (std::find(known.begin(), known.end(), key) != known.end()) {
      // yaml-cpp keeps both and reads the first: a second one would be ignored without a word.
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) throw ConfigError(file, FieldPath(field_prefix, key), "key given twice");
      seen.push_back(key);
      continue;
    }
    const std::string shown = key.size() > 60 ? key.substr(0, 60) + "..." : key;
    const std::string nearest = NearestName(key, std::vector<std::string_view>(known));
    throw ConfigError(file, FieldPath(field_prefix, shown),
                      nearest.empty() ? "unknown key; expected one of " + KeyList(known) : "unknown key, did you mean " + nearest + "?");
  }
}

}  // namespace birdseye::util
