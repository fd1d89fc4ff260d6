#include "core/field/field_layout.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "core/util/yaml_fields.h"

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
    if (f.id == id) {
      if (!f.surveyed) return std::nullopt;
      return place(f.PolygonFromTag(), f.size);
    }
  }
  for (const auto& l : landmarks) {
    if (l.id == id) return place(l.polygon_from_tag, l.size);
  }
  return std::nullopt;
}

namespace {

using util::CheckKeys;
using util::CheckRange;
using util::OptionalNumber;
using util::RequireNumber;

std::string Index(const std::string& list, size_t i) { return list + "[" + std::to_string(i) + "]"; }

// The ranges of a field file's numbers (documented in field_layout.h).
const util::Range kCoordinate = util::Within(-kMaxCoordinate, kMaxCoordinate, "m");
const util::Range kAngle = util::Within(-kMaxAngle, kMaxAngle, "rad");
const util::Range kTagSize = util::Positive(kMaxTagSize, "m");

double PositiveSize(const YAML::Node& n, const std::string& path, const std::string& field) {
  return RequireNumber(n, "size", kTagSize, path, field);
}

int TagId(const YAML::Node& n, const std::string& key, const std::string& path, const std::string& field) {
  return static_cast<int>(util::RequireInteger(n, key, 0, kTagIds - 1, path, field));
}

std::string Name(const YAML::Node& n, const std::string& path, const std::string& field) {
  return util::RequireName(n, "name", kMaxNameLength, path, field);
}

LandmarkTag ParseLandmark(const YAML::Node& n, const std::string& path, const std::string& field) {
  CheckKeys(n, {"id", "size", "position", "quaternion", "rpy"}, path, field);
  LandmarkTag l;
  l.id = TagId(n, "id", path, field);
  l.size = PositiveSize(n, path, field);
  const auto p = util::RequireNumbers(n, "position", 3, kCoordinate, path, field);
  l.polygon_from_tag.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  if (n["quaternion"] && n["rpy"]) throw ConfigError(path, field, "give quaternion or rpy, not both");
  if (n["quaternion"]) {
    const auto q = util::RequireNumbers(n, "quaternion", 4, util::Within(-2, 2), path, field);
    Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (quat.norm() < 1e-6) throw ConfigError(path, field + ".quaternion", "must not be zero");
    l.polygon_from_tag.linear() = quat.normalized().toRotationMatrix();
  } else if (n["rpy"]) {
    const auto r = util::RequireNumbers(n, "rpy", 3, kAngle, path, field);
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

FieldLayout LoadFieldLayout(const std::string& path, Unsurveyed unsurveyed) {
  const YAML::Node root = util::LoadYamlFile(path);
  if (!root.IsMap()) throw ConfigError(path, "", "expected a YAML map at the top level");
  CheckKeys(root, {"units", "tag_family", "polygon", "floor_tags", "landmarks", "lanes", "regions", "lines", "background", "robots"},
            path, "");
  FieldLayout f;
  const std::string units = Optional<std::string>(root, "units", "m", path, "");
  if (units != "m") throw ConfigError(path, "units", "only 'm' (metres) is supported, got '" + units + "'");
  f.tag_family = Optional<std::string>(root, "tag_family", "tag36h11", path, "");
  if (f.tag_family != "tag36h11") {
    throw ConfigError(path, "tag_family", "only tag36h11 is supported, got '" + f.tag_family + "'");
  }
  if (root["polygon"]) {
    CheckKeys(root["polygon"], {"width", "length"}, path, "polygon");
    f.width = RequireNumber(root["polygon"], "width", util::Within(0, kMaxCoordinate, "m"), path, "polygon");
    f.length = RequireNumber(root["polygon"], "length", util::Within(0, kMaxCoordinate, "m"), path, "polygon");
  }
  std::map<int, std::string> seen;  // tag id -> where it was first listed
  auto claim = [&](int id, const std::string& field) {
    const auto [it, fresh] = seen.emplace(id, field);
    if (!fresh) {
      throw ConfigError(path, field + ".id",
                        "tag id " + std::to_string(id) + " is listed twice (first at " + it->second + ")");
    }
  };
  auto list = [&](const char* key) {
    const YAML::Node n = root[key];
    if (n && !n.IsSequence() && !n.IsNull()) throw ConfigError(path, key, "expected a list");
    if (n && n.size() > kMaxListLength) {
      throw ConfigError(path, key, "at most " + std::to_string(kMaxListLength) + " entries, got " + std::to_string(n.size()));
    }
    return n && n.IsSequence() ? n : YAML::Node();
  };
  if (const auto tags = list("floor_tags")) {
    for (size_t i = 0; i < tags.size(); ++i) {
      const std::string field = Index("floor_tags", i);
      CheckKeys(tags[i], {"id", "size", "x", "y", "yaw", "surveyed", "anchor", "sigma_mm"}, path, field);
      FloorTag t;
      t.id = TagId(tags[i], "id", path, field);
      t.size = PositiveSize(tags[i], path, field);
      t.surveyed = Optional<bool>(tags[i], "surveyed", true, path, field);
      if (!t.surveyed && unsurveyed == Unsurveyed::kRefuse) {
        throw ConfigError(path, field + " (id " + std::to_string(t.id) + ")",
                          "surveyed: false \u2014 run birdseye-calib survey first");
      }
      // An unsurveyed tag may omit its position; one it gives is kept as a rough hint.
      t.x = t.surveyed ? RequireNumber(tags[i], "x", kCoordinate, path, field) : OptionalNumber(tags[i], "x", 0.0, kCoordinate, path, field);
      t.y = t.surveyed ? RequireNumber(tags[i], "y", kCoordinate, path, field) : OptionalNumber(tags[i], "y", 0.0, kCoordinate, path, field);
      t.yaw = OptionalNumber(tags[i], "yaw", 0.0, kAngle, path, field);
      t.anchor = Optional<bool>(tags[i], "anchor", false, path, field);
      t.sigma_mm = OptionalNumber(tags[i], "sigma_mm", 0.0, util::Within(0, 1e6, "mm"), path, field);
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
  auto points = [&](const YAML::Node& n, const std::string& key, size_t least, const std::string& field) {
    std::vector<Eigen::Vector2d> out;
    const YAML::Node p = n[key];
    if (!p || !p.IsSequence()) throw ConfigError(path, field + "." + key, "expected a list of [x, y] points");
    if (p.size() > kMaxListLength) {
      throw ConfigError(path, field + "." + key, "at most " + std::to_string(kMaxListLength) + " points, got " + std::to_string(p.size()));
    }
    for (size_t k = 0; k < p.size(); ++k) {
      const std::string at = field + "." + key + "[" + std::to_string(k) + "]";
      std::vector<double> xy;
      try {
        xy = p[k].as<std::vector<double>>();
      } catch (const YAML::Exception&) {
      }
      if (xy.size() != 2) throw ConfigError(path, at, "expected [x, y]");
      out.emplace_back(CheckRange(xy[0], kCoordinate, path, at + "[0]"), CheckRange(xy[1], kCoordinate, path, at + "[1]"));
    }
    if (out.size() < least) {
      throw ConfigError(path, field + "." + key, "needs at least " + std::to_string(least) + " points, got " + std::to_string(out.size()));
    }
    return out;
  };
  if (const auto lanes = list("lanes")) {
    for (size_t i = 0; i < lanes.size(); ++i) {
      const std::string field = Index("lanes", i);
      CheckKeys(lanes[i], {"name", "width", "centre"}, path, field);
      Lane l;
      l.name = Name(lanes[i], path, field);
      l.width = RequireNumber(lanes[i], "width", util::Positive(kMaxCoordinate, "m"), path, field);
      l.centre = points(lanes[i], "centre", 2, field);
      f.lanes.push_back(l);
    }
  }
  if (const auto regions = list("regions")) {
    for (size_t i = 0; i < regions.size(); ++i) {
      const std::string field = Index("regions", i);
      CheckKeys(regions[i], {"name", "outline"}, path, field);
      Region r;
      r.name = Name(regions[i], path, field);
      r.outline = points(regions[i], "outline", 3, field);
      f.regions.push_back(r);
    }
  }
  if (const auto lines = list("lines")) {
    for (size_t i = 0; i < lines.size(); ++i) {
      const std::string field = Index("lines", i);
      CheckKeys(lines[i], {"name", "points"}, path, field);
      Line l;
      l.name = Name(lines[i], path, field);
      const auto ends = points(lines[i], "points", 2, field);
      if (ends.size() != 2) throw ConfigError(path, field + ".points", "a line has exactly 2 points, got " + std::to_string(ends.size()));
      if ((ends[0] - ends[1]).norm() < 1e-6) throw ConfigError(path, field + ".points", "the two points coincide");
      l.a = ends[0];
      l.b = ends[1];
      f.lines.push_back(l);
    }
  }
  if (root["background"]) {
    const YAML::Node b = root["background"];
    CheckKeys(b, {"image", "x", "y", "width"}, path, "background");
    f.background.image = Require<std::string>(b, "image", path, "background");
    if (!f.background.image.empty() && f.background.image[0] != '/') {
      f.background.image = (std::filesystem::path(path).parent_path() / f.background.image).string();
    }
    f.background.x = OptionalNumber(b, "x", 0.0, kCoordinate, path, "background");
    f.background.y = OptionalNumber(b, "y", 0.0, kCoordinate, path, "background");
    f.background.width = RequireNumber(b, "width", util::Positive(kMaxCoordinate, "m"), path, "background");
  }
  std::set<std::string> names;
  if (const auto robots = list("robots")) {
    for (size_t i = 0; i < robots.size(); ++i) {
      const std::string field = Index("robots", i);
      CheckKeys(robots[i], {"name", "tag", "size", "height", "yaw_offset", "radius"}, path, field);
      Robot r;
      r.name = Name(robots[i], path, field);
      r.tag = TagId(robots[i], "tag", path, field);
      r.size = PositiveSize(robots[i], path, field);
      r.height = RequireNumber(robots[i], "height", util::Within(0, kMaxRobotHeight, "m"), path, field);
      r.yaw_offset = OptionalNumber(robots[i], "yaw_offset", 0.0, kAngle, path, field);
      r.radius = OptionalNumber(robots[i], "radius", 0.0, util::Within(0, kMaxRobotRadius, "m"), path, field);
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
        << YAML::Value << t.size;
    if (t.surveyed) {
      out << YAML::Key << "x" << YAML::Value << t.x << YAML::Key << "y" << YAML::Value << t.y << YAML::Key << "yaw"
          << YAML::Value << t.yaw;
    }
    if (!t.surveyed || t.anchor || t.sigma_mm > 0) out << YAML::Key << "surveyed" << YAML::Value << t.surveyed;
    if (t.anchor || t.sigma_mm > 0) {
      out << YAML::Key << "anchor" << YAML::Value << t.anchor << YAML::Key << "sigma_mm" << YAML::Value << t.sigma_mm;
    }
    out << YAML::EndMap;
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
  out << YAML::EndSeq;
  auto put_points = [&](const std::vector<Eigen::Vector2d>& pts) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& p : pts) out << YAML::Flow << std::vector<double>{p.x(), p.y()};
    out << YAML::EndSeq;
  };
  if (!f.lanes.empty()) {
    out << YAML::Key << "lanes" << YAML::Value << YAML::BeginSeq;
    for (const auto& l : f.lanes) {
      out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << l.name << YAML::Key << "width" << YAML::Value << l.width
          << YAML::Key << "centre" << YAML::Value;
      put_points(l.centre);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (!f.regions.empty()) {
    out << YAML::Key << "regions" << YAML::Value << YAML::BeginSeq;
    for (const auto& r : f.regions) {
      out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.name << YAML::Key << "outline" << YAML::Value;
      put_points(r.outline);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (!f.lines.empty()) {
    out << YAML::Key << "lines" << YAML::Value << YAML::BeginSeq;
    for (const auto& l : f.lines) {
      out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << l.name << YAML::Key << "points" << YAML::Value;
      put_points({l.a, l.b});
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (!f.background.image.empty()) {
    out << YAML::Key << "background" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "image" << YAML::Value
        << f.background.image << YAML::Key << "x" << YAML::Value << f.background.x << YAML::Key << "y" << YAML::Value
        << f.background.y << YAML::Key << "width" << YAML::Value << f.background.width << YAML::EndMap;
  }
  out << YAML::EndMap;
  std::ofstream file(path);
  if (!file) throw ConfigError(path, "", "cannot open for writing");
  file << out.c_str() << "\n";
}

}  // namespace birdseye::field
