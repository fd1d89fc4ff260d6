#pragma once
// Reading YAML configuration files with errors that name the file and the field: the loader and
// the typed key readers every config file (field, zone, camera, scene) goes through.
#include <string>

#include <yaml-cpp/yaml.h>

#include "core/util/config_error.h"

namespace birdseye::util {

// Loads a YAML file; throws ConfigError naming the file when it is missing or malformed (with
// the parser's line and column).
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

}  // namespace birdseye::util
