#pragma once
// Reading YAML configuration files with errors that name the file and the field: the loader and
// the typed key readers every config file (field, zone, camera, scene, world) goes through.
// Every number a loader reads is finite and within a stated range (Range), and every map's keys
// are checked against the keys it knows (CheckKeys), so that a typo is refused with the nearest
// known name instead of silently falling back to a default.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/util/config_error.h"

namespace birdseye::util {

// Loads a YAML file; throws ConfigError naming the file when it is missing or malformed (with
// the parser's line and column), also for nesting deeper than yaml-cpp's depth guard.
YAML::Node LoadYamlFile(const std::string& path);

// Reads node[key] as T; throws ConfigError naming file and field path ("robots[2].height") when
// the key is missing or has the wrong type.
template <typename T>
T Require(const YAML::Node& node, const std::string& key, const std::string& file,
          const std::string& field_prefix) {
  const std::string field = field_prefix.empty() ? key : field_prefix + "." + key;
  if (!node.IsMap() || !node[key]) throw ConfigError(file, field, "missing required key");
  try {
    return node[key].as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(file, field, "has the wrong type or value '" + YAML::Dump(node[key]) + "'");
  }
}

// Like Require, but returns fallback when the key is absent.
template <typename T>
T Optional(const YAML::Node& node, const std::string& key, const T& fallback,
           const std::string& file, const std::string& field_prefix) {
  if (!node.IsMap() || !node[key]) return fallback;
  return Require<T>(node, key, file, field_prefix);
}

// "prefix.key", or key when prefix is empty.
std::string FieldPath(const std::string& prefix, const std::string& key);

// node[key] as a finite number in range (Require's errors for a missing key or a non-number).
double RequireNumber(const YAML::Node& node, const std::string& key, const Range& range, const std::string& file,
                     const std::string& field_prefix);
// The same, fallback when the key is absent.
double OptionalNumber(const YAML::Node& node, const std::string& key, double fallback, const Range& range,
                      const std::string& file, const std::string& field_prefix);
// node[key] as an integer within lo..hi (a fraction or an integer past 64 bits is a wrong type).
int64_t RequireInteger(const YAML::Node& node, const std::string& key, int64_t lo, int64_t hi, const std::string& file,
                       const std::string& field_prefix);
int64_t OptionalInteger(const YAML::Node& node, const std::string& key, int64_t fallback, int64_t lo, int64_t hi,
                        const std::string& file, const std::string& field_prefix);
// node[key] as a list of `count` numbers (any count when 0), each finite and in range; errors
// name the element ("camera.distortion[3]").
std::vector<double> RequireNumbers(const YAML::Node& node, const std::string& key, size_t count, const Range& range,
                                   const std::string& file, const std::string& field_prefix);

// node[key] as a name: 1..max_length characters, none of them a control character.
std::string RequireName(const YAML::Node& node, const std::string& key, size_t max_length, const std::string& file,
                        const std::string& field_prefix);
// The same, fallback when the key is absent.
std::string OptionalName(const YAML::Node& node, const std::string& key, const std::string& fallback, size_t max_length,
                         const std::string& file, const std::string& field_prefix);

// Throws ConfigError unless node is a map whose keys are all in `known`: "FILE: PREFIX.KEY:
// unknown key, did you mean NEAREST?" (the nearest by edit distance when it is close, else the
// list of known keys); a known key given twice and a non-map ("expected a map with keys ...")
// are refused too. Call it on every mapping a
// loader reads, with every key it reads there.
void CheckKeys(const YAML::Node& node, std::initializer_list<std::string_view> known, const std::string& file,
               const std::string& field_prefix);

// The candidate nearest to name by edit distance (insertions, deletions, substitutions and
// swaps of neighbours, case-insensitive) when it is close: at most 1 edit for names shorter than
// 4 characters, else max(2, |name| / 3); "" when none is.
std::string NearestName(std::string_view name, const std::vector<std::string_view>& candidates);

}  // namespace birdseye::util
