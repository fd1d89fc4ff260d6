#include "core/field/field_layout.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "core/util/error.h"

namespace birdseye::field {

using util::ConfigError;
using util::Optional;
using util::Require;

geometry::Isometry3 FloorTag::PolygonFromTag() const {
  geometry::Isometry3 t = geometry::Isometry3::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0) + t.linear() * Eigen::Vector3d(size / 2, size / 2, 0);
  return t;
}

const Robot* FieldLayout::FindRobot(int tag) const {
  for (const auto& r : robots) {
    if (r.tag == tag) return &r;
  }
  return nullptr;
}

std::array<Eigen::Vector3d, 4> TagCornersInTag(double size) {
  const double h = size / 2;
  return {Eigen::Vector3d(-h, -h, 0), Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(h, h, 0),
          Eigen::Vector3d(-h, h, 0)};
}

std::optional<std::array<Eigen::Vector3d, 4>> FieldLayout::KnownTagCorners(int id) const {
  auto place = [](const geometry::Isometry3& t, double size) {
    auto c = TagCornersInTag(size);
    for (auto& p : c) p = t * p;
    return c;
  };
  for (const auto& f : floor_tags) {
    if (f.id == id) return place(f.PolygonFromTag(), f.size);
  }
  for (const auto& l : landmarks) {
    if (l.id == id) return place(l.polygon_from_tag, l.size);
  }
  return std::nullopt;
}

namespace {

std::string Index(const std::string& list, size_t i) { return list + "[" + std::to_string(i) + "]"; }

double PositiveSize(const YAML::Node& n, const std::string& path, const std::string& field) {
  const double size = Require<double>(n, "size", path, field);
  if (!(size > 0)) throw ConfigError(path, field + ".size", "must be positive, got " + std::to_string(size));
  return size;
}

std::vector<double> FixedList(const YAML::Node& n, const std::string& key, size_t count,
                              const std::string& path, const std::string& field) {
  const auto v = Require<std::vector<double>>(n, key, path, field);
  if (v.size() != count) {
    throw ConfigError(path, field + "." + key,
                      "expected " + std::to_string(count) + " numbers, got " + std::to_string(v.size()));
  }
  return v;
}

LandmarkTag ParseLandmark(const YAML::Node& n, const std::string& path, const std::string& field) {
  LandmarkTag l;
  l.id = Require<int>(n, "id", path, field);
  l.size = PositiveSize(n, path, field);
  const auto p = FixedList(n, "position", 3, path, field);
  l.polygon_from_tag.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  if (n["quaternion"]) {
    const auto q = FixedList(n, "quaternion", 4, path, field);
    Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (quat.norm() < 1e-9) throw ConfigError(path, field + ".quaternion", "must not be zero");
    l.polygon_from_tag.linear() = quat.normalized().toRotationMatrix();
  } else if (n["rpy"]) {
    const auto r = FixedList(n, "rpy", 3, path, field);
    l.polygon_from_tag.linear() = (Eigen::AngleAxisd(r[2], Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(r[1], Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
  } else {
    throw ConfigError(path, field, "needs an orientation: quaternion [w, x, y, z] or rpy [r, p, y]");
  }
  return l;
}

}  // namespace

FieldLayout LoadFieldLayout(const std::string& path) {
  const YAML::Node root = util::LoadYamlFile(path);
  if (!root.IsMap()) throw ConfigError(path, "", "expected a YAML map at the top level");
  FieldLayout f;
  const std::string units = Optional<std::string>(root, "units", "m", path, "");
  if (units != "m") throw ConfigError(path, "units", "only 'm' (metres) is supported, got '" + units + "'");
  f.tag_family = Optional<std::string>(root, "tag_family", "tag36h11", path, "");
  if (f.tag_family != "tag36h11") {
    throw ConfigError(path, "tag_family", "only tag36h11 is supported, got '" + f.tag_family + "'");
  }
  if (root["polygon"]) {
    f.width = Require<double>(root["polygon"], "width", path, "polygon");
    f.length = Require<double>(root["polygon"], "length", path, "polygon");
  }
  std::map<int, std::string> seen;  // tag id -> where it was first listed
  auto claim = [&](int id, const std::string& field) {
    if (id < 0 || id >= 587) throw ConfigError(path, field + ".id", "tag36h11 ids are 0..586, got " + std::to_string(id));
    const auto [it, fresh] = seen.emplace(id, field);
    if (!fresh) {
      throw ConfigError(path, field + ".id",
                        "tag id " + std::to_string(id) + " is listed twice (first at " + it->second + ")");
    }
  };
  auto list = [&](const char* key) {
    const YAML::Node n = root[key];
    if (n && !n.IsSequence()) throw ConfigError(path, key, "expected a list");
    return n;
  };
  if (const auto tags = list("floor_tags")) {
    for (size_t i = 0; i < tags.size(); ++i) {
      const std::string field = Index("floor_tags", i);
      FloorTag t;
      t.id = Require<int>(tags[i], "id", path, field);
      t.size = PositiveSize(tags[i], path, field);
      t.x = Require<double>(tags[i], "x", path, field);
      t.y = Require<double>(tags[i], "y", path, field);
      t.yaw = Optional<double>(tags[i], "yaw", 0.0, path, field);
      claim(t.id, field);
      f.floor_tags.push_back(t);
    }
  }
  if (const auto tags = list("landmarks")) {
    for (size_t i = 0; i < tags.size(); ++i) {
      const std::string field = Index("landmarks", i);
      f.landmarks.push_back(ParseLandmark(tags[i], path, field));
      claim(f.landmarks.back().id, field);
    }
  }
  std::set<std::string> names;
  if (const auto robots = list("robots")) {
    for (size_t i = 0; i < robots.size(); ++i) {
      const std::string field = Index("robots", i);
      Robot r;
      r.name = Require<std::string>(robots[i], "name", path, field);
      r.tag = Require<int>(robots[i], "tag", path, field);
      r.size = PositiveSize(robots[i], path, field);
      r.height = Require<double>(robots[i], "height", path, field);
      if (r.height < 0) throw ConfigError(path, field + ".height", "must not be negative");
      r.yaw_offset = Optional<double>(robots[i], "yaw_offset", 0.0, path, field);
      r.radius = Optional<double>(robots[i], "radius", 0.0, path, field);
      if (!names.insert(r.name).second) throw ConfigError(path, field + ".name", "robot name '" + r.name + "' is listed twice");
      const auto [it, fresh] = seen.emplace(r.tag, field);
      if (!fresh) {
        throw ConfigError(path, field + ".tag",
                          "tag id " + std::to_string(r.tag) + " is listed twice (first at " + it->second + ")");
      }
      f.robots.push_back(r);
    }
  }
  return f;
}

void SaveFieldLayout(const std::string& path, const FieldLayout& f) {
  YAML::Emitter out;
  out << YAML::Precision(17) << YAML::BeginMap;
  out << YAML::Key << "units" << YAML::Value << "m";
  out << YAML::Key << "tag_family" << YAML::Value << f.tag_family;
  if (f.width > 0 || f.length > 0) {
    out << YAML::Key << "polygon" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "width"
        << YAML::Value << f.width << YAML::Key << "length" << YAML::Value << f.length << YAML::EndMap;
  }
  out << YAML::Key << "floor_tags" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : f.floor_tags) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << t.id << YAML::Key << "size"
        << YAML::Value << t.size << YAML::Key << "x" << YAML::Value << t.x << YAML::Key << "y" << YAML::Value
        << t.y << YAML::Key << "yaw" << YAML::Value << t.yaw << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "landmarks" << YAML::Value << YAML::BeginSeq;
  for (const auto& l : f.landmarks) {
    const Eigen::Quaterniond q(l.polygon_from_tag.linear());
    const Eigen::Vector3d p = l.polygon_from_tag.translation();
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << l.id << YAML::Key << "size"
        << YAML::Value << l.size << YAML::Key << "position" << YAML::Value
        << std::vector<double>{p.x(), p.y(), p.z()} << YAML::Key << "quaternion" << YAML::Value
        << std::vector<double>{q.w(), q.x(), q.y(), q.z()} << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "robots" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : f.robots) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.name << YAML::Key << "tag"
        << YAML::Value << r.tag << YAML::Key << "size" << YAML::Value << r.size << YAML::Key << "height"
        << YAML::Value << r.height << YAML::Key << "yaw_offset" << YAML::Value << r.yaw_offset << YAML::Key
        << "radius" << YAML::Value << r.radius << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw ConfigError(path, "", "cannot open for writing");
  file << out.c_str() << "\n";
}

}  // namespace birdseye::field
