// Hostile files, fed to the programs that read them as a user would: at least 30 malformed files
// of every kind (field, zone, camera, scene, world, positions, trajectory CSV and TUM, image),
// generated here from valid bases by mutations (NaN, inf, 1e300, negatives, ids out of range,
// wrong types, missing and misspelt keys, truncation, binary junk, deep nesting, alias bombs,
// huge headers) plus the named cases. Each must exit 2 within the timeout (no hang), not
// by a signal (no crash), with the file's path and the field (or the line, for a file that does
// not parse) on stderr. Each valid base is run once too, so that a refusal is the mutation's.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/shell.h"

namespace birdseye {
namespace {

namespace fs = std::filesystem;
using birdseye::testing_util::ReadFile;

using testing_util::Outcome;
using testing_util::Shell;

std::string Bin(const std::string& name) { return testing_util::FindBin(name, {"node", "calib", "sim", "eval"}); }

void Write(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// One malformed file: its bytes and what stderr must name besides the path (a field such as
// "robots[0].height", or "" when any "PATH: ..." error will do: truncation, junk).
struct Case {
  std::string name;
  std::string bytes;
  std::string needle;
};

// The base with its first `from` replaced by `to` (the test fails if `from` is not there).
std::string Edit(const std::string& base, const std::string& from, const std::string& to) {
  const size_t at = base.find(from);
  EXPECT_NE(at, std::string::npos) << "base has no '" << from << "'";
  if (at == std::string::npos) return base;
  return base.substr(0, at) + to + base.substr(at + from.size());
}

// The base with the whole line that starts with `prefix` replaced by `line`.
std::string ReplaceLine(const std::string& base, const std::string& prefix, const std::string& line) {
  const size_t at = base.find("\n" + prefix);
  EXPECT_NE(at, std::string::npos) << "base has no line '" << prefix << "'";
  if (at == std::string::npos) return base;
  return base.substr(0, at + 1) + line + base.substr(base.find('\n', at + 1));
}

std::string Junk(uint32_t seed, size_t n) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(rng() & 0xFF);
  return s;
}

// Whole-file mutations every YAML kind gets.
std::vector<Case> YamlGeneric(const std::string& base) {
  std::string alias = "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i <= 9; ++i) {
    alias += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) alias += std::string(k ? ", " : "") + "*a" + std::to_string(i - 1);
    alias += "]\n";
  }
  return {
      {"empty", "", ""},
      {"scalar", "just some text\n", ""},
      {"list", "- 1\n- 2\n", ""},
      // Cut inside the last flow collection ("{..., " or "[..., "), and inside the first key.
      {"truncated_in_flow", base.substr(0, base.rfind(", ")), "malformed YAML"},
      {"truncated_in_key", base.substr(0, base.find(':', base.find_first_not_of("# \n"))), ""},
      {"junk", Junk(1, 300), ""},
      {"junk_after", base + Junk(2, 64), ""},
      {"nul_bytes", Edit(base, "\n", std::string("\n\0\0\0", 4)), ""},
      {"deep_lists", std::string(20000, '[') + std::string(20000, ']') + "\n", "malformed YAML"},
      {"deep_maps", [] {
         std::string s;
         for (int i = 0; i < 5000; ++i) s += "{a: ";
         return s + "1" + std::string(5000, '}') + "\n";
       }(), ""},
      {"unclosed", base + "\nextra: {a: [1, 2\n", "malformed YAML"},
      {"unknown_key", base + "\nbogus_key: 1\n", "bogus_key: unknown key"},
      {"long_key", base + "\n" + std::string(100000, 'k') + ": 1\n", "malformed YAML"},  // yaml-cpp: keys of at most 1024 characters
      {"alias_bomb", base + "\n" + alias, "unknown key"},
  };
}

class BadInput : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(testing::TempDir()) / "birdseye_bad_input";
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "frames");
    // Tests run from the repository root: the shipped examples are the valid bases.
    field_ = ReadFile("deploy/examples/field.yaml");
    zone_ = ReadFile("deploy/examples/zone1.yaml");
    positions_ = ReadFile("deploy/examples/positions.csv");
    ASSERT_FALSE(field_.empty());
    ASSERT_FALSE(zone_.empty());
    Write(dir_ / "field.yaml", field_);
    Write(dir_ / "zone.yaml", zone_);
    // A blank frame of the zone's size: the node reads it and finds no tags.
    cv::Mat gray(540, 960, CV_8UC1, cv::Scalar(128));
    cv::imwrite((dir_ / "frames" / "f0.png").string(), gray);
    cv::imwrite((dir_ / "floor.png").string(), gray);
    cv::imwrite((dir_ / "floor.jpg").string(), gray);
    Write(dir_ / "camera.yaml", kCamera);
    Write(dir_ / "frames.jsonl", "{\"t_capture_ns\": 0, \"seq\": 0, \"detections\": [{\"tag\": 100, \"x\": 1, \"y\": 1, \"yaw\": 0}]}\n");
  }
  static std::string D(const std::string& name) { return (dir_ / name).string(); }

  // Writes every case under KIND/, runs command(path) on each, and checks exit 2, no signal, no
  // hang, the path and the needle on stderr. valid: the base, which must not be refused as bad
  // input (exit 0, or exit 2 for a reason other than the file).
  void RunKind(const std::string& kind, const std::string& ext, const std::vector<Case>& cases,
               const std::function<std::string(const std::string&)>& command) {
    ASSERT_GE(cases.size(), 30u) << kind;
    fs::create_directories(dir_ / kind);
    const auto start = std::chrono::steady_clock::now();
    int refused = 0;
    for (const auto& c : cases) {
      const std::string path = (dir_ / kind / (c.name + ext)).string();
      Write(path, c.bytes);
      // KILL after 20 s: a hang shows as status 137, which is not 2.
      const Outcome o = Shell("timeout -s KILL 20 " + command(path));
      const bool names_file = o.output.find(path + ": ") != std::string::npos;
      const bool names_field = c.needle.empty() || o.output.find(c.needle) != std::string::npos;
      if (o.status == 2 && names_file && names_field) {
        ++refused;
        continue;
      }
      ADD_FAILURE() << kind << "/" << c.name << ": status " << o.status << (o.status > 128 ? " (signal or hang)" : "")
                    << (names_file ? "" : ", path not named") << (names_field ? "" : ", no '" + c.needle + "'") << "\n"
                    << o.output.substr(0, 800);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %d/%zu malformed files refused with exit 2 naming the file, %.1f s\n", kind.c_str(), refused, cases.size(), s);
  }

  static constexpr const char* kCamera =
      "image_width: 960\n"
      "image_height: 540\n"
      "camera_name: zone1\n"
      "camera_matrix: {rows: 3, cols: 3, data: [711.8, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]}\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients: {rows: 1, cols: 5, data: [-0.08, 0.015, -0.0002, 0.0003, 0]}\n"
      "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
      "projection_matrix: {rows: 3, cols: 4, data: [711.8, 0, 481.6, 0, 0, 711.1, 271.3, 0, 0, 0, 1, 0]}\n";

  static fs::path dir_;
  static std::string field_, zone_, positions_;
};
fs::path BadInput::dir_;
std::string BadInput::field_, BadInput::zone_, BadInput::positions_;

// The node as a user starts it on one image; the zone or field under test replaces one of them.
std::string Node(const std::string& zone, const std::string& field, const std::string& source) {
  return Bin("birdseye-node") + " --zone " + zone + " --field " + field + " --source '" + source + "' --max-frames 1";
}

TEST_F(BadInput, FieldFiles) {
  const std::string& b = field_;
  const std::string r1 = "{name: r1, tag: 100, size: 0.10, height: 0.12}";
  auto robot = [&](const std::string& to) { return Edit(b, r1, to); };
  std::vector<Case> cases = {
      // The named cases.
      {"height_nan", robot("{name: r1, tag: 100, size: 0.10, height: .nan}"), "robots[0].height"},
      {"height_inf", robot("{name: r1, tag: 100, size: 0.10, height: .inf}"), "robots[0].height"},
      {"height_1e300", robot("{name: r1, tag: 100, size: 0.10, height: 1e300}"), "robots[0].height"},
      {"tag_99999", robot("{name: r1, tag: 99999, size: 0.10, height: 0.12}"), "robots[0].tag: expected an integer in 0..586"},
      {"tag_minus_1", robot("{name: r1, tag: -1, size: 0.10, height: 0.12}"), "robots[0].tag: expected an integer in 0..586"},
      {"robtos", Edit(b, "\nrobots:", "\nrobtos:"), "robtos: unknown key, did you mean robots?"},
      {"radius_negative", Edit(b, "radius: 0.09", "radius: -0.09"), "robots[1].radius"},
      // Numbers of every other kind.
      {"height_negative", robot("{name: r1, tag: 100, size: 0.10, height: -0.12}"), "robots[0].height"},
      {"tag_huge", robot("{name: r1, tag: 99999999999, size: 0.10, height: 0.12}"), "robots[0].tag"},
      {"tag_fraction", robot("{name: r1, tag: 100.5, size: 0.10, height: 0.12}"), "robots[0].tag"},
      {"tag_text", robot("{name: r1, tag: hundred, size: 0.10, height: 0.12}"), "robots[0].tag"},
      {"size_zero", robot("{name: r1, tag: 100, size: 0, height: 0.12}"), "robots[0].size"},
      {"size_nan", robot("{name: r1, tag: 100, size: .nan, height: 0.12}"), "robots[0].size"},
      {"yaw_offset_inf", Edit(b, "yaw_offset: 1.5707963267948966", "yaw_offset: .inf"), "robots[1].yaw_offset"},
      {"hieght", robot("{name: r1, tag: 100, size: 0.10, hieght: 0.12}"), "robots[0].hieght: unknown key, did you mean height?"},
      {"height_missing", robot("{name: r1, tag: 100, size: 0.10}"), "robots[0].height: missing"},
      {"name_empty", robot("{name: \"\", tag: 100, size: 0.10, height: 0.12}"), "robots[0].name"},
      {"name_twice", robot("{name: r2, tag: 100, size: 0.10, height: 0.12}"), "robots[1].name"},
      {"robot_not_map", robot("r1"), "robots[0]: expected a map"},
      {"floor_x_nan", Edit(b, "{id: 0, size: 0.16, x: 0.20", "{id: 0, size: 0.16, x: .nan"), "floor_tags[0].x"},
      {"floor_y_1e300", Edit(b, "{id: 0, size: 0.16, x: 0.20, y: 0.20}", "{id: 0, size: 0.16, x: 0.20, y: 1e300}"), "floor_tags[0].y"},
      {"floor_yaw_inf", Edit(b, "yaw: 0.0}", "yaw: -.inf}"), "floor_tags[1].yaw"},
      {"floor_id_587", Edit(b, "{id: 0, size: 0.16", "{id: 587, size: 0.16"), "floor_tags[0].id: expected an integer in 0..586"},
      {"floor_id_twice", Edit(b, "{id: 1, size: 0.16", "{id: 0, size: 0.16"), "floor_tags[1].id: tag id 0 is listed twice"},
      {"floor_size_negative", Edit(b, "{id: 0, size: 0.16", "{id: 0, size: -0.16"), "floor_tags[0].size"},
      {"floor_typo", Edit(b, "{id: 0, size: 0.16, x: 0.20, y: 0.20}", "{id: 0, size: 0.16, x: 0.20, yy: 0.20}"),
       "floor_tags[0].yy: unknown key, did you mean y?"},
      {"landmark_position_nan", Edit(b, "position: [3.0, 4.0, 0.5]", "position: [3.0, .nan, 0.5]"), "landmarks[0].position[1]"},
      {"landmark_rpy_1e300", Edit(b, "rpy: [1.5707963267948966, 0, 0]", "rpy: [1e300, 0, 0]"), "landmarks[0].rpy[0]"},
      {"landmark_quaternion_zero", Edit(b, "rpy: [1.5707963267948966, 0, 0]", "quaternion: [0, 0, 0, 0]"), "landmarks[0].quaternion"},
      {"lane_width_zero", Edit(b, "{name: outer, width: 0.30", "{name: outer, width: 0"), "lanes[0].width"},
      {"lane_point_inf", Edit(b, "[[0.5, 0.5], [5.5, 0.5]", "[[0.5, .inf], [5.5, 0.5]"), "lanes[0].centre[0][1]"},
      {"region_short", Edit(b, "[[2.6, 1.6], [3.4, 1.6], [3.4, 2.4], [2.6, 2.4]]", "[[2.6, 1.6], [3.4, 1.6]]"), "regions[0].outline"},
      {"line_same_points", Edit(b, "[[3.0, 0.0], [3.0, 1.0]]", "[[3.0, 0.0], [3.0, 0.0]]"), "lines[0].points"},
      {"polygon_negative", Edit(b, "{width: 6.0, length: 4.0}", "{width: -6.0, length: 4.0}"), "polygon.width"},
      {"units_mm", Edit(b, "units: m ", "units: mm "), "units"},
      {"family", Edit(b, "tag_family: tag36h11", "tag_family: tag16h5"), "tag_family"},
      {"floor_tags_map", "floor_tags: {id: 1}\n", "floor_tags: expected a list"},
      {"key_twice", b + "\nunits: m\n", "units: key given twice"},
  };
  for (auto& c : YamlGeneric(b)) cases.push_back(c);
  const Outcome valid = Shell(Node(D("zone.yaml"), D("field.yaml"), "images:" + D("frames")));
  ASSERT_EQ(valid.status, 0) << valid.output;
  RunKind("field", ".yaml", cases, [&](const std::string& p) { return Node(D("zone.yaml"), p, "images:" + D("frames")); });
}

TEST_F(BadInput, ZoneFiles) {
  const std::string& b = zone_;
  const std::string rot = "rotation: [0.99992007545626393";
  const std::string tr = "translation: [1.2637869831291686, 0.91445341327793583, 1.9999718308879741]";
  const std::string k = "fx_fy_cx_cy: [711.82222222222208";
  const std::string d = "distortion: [-0.080000000000000002";
  std::vector<Case> cases = {
      // The named cases: NaN, inf, 1e300 in the rotation, fx and distortion; a camera below the floor.
      {"rotation_nan", Edit(b, rot, "rotation: [.nan"), "polygon_from_camera.rotation[0]"},
      {"rotation_inf", Edit(b, rot, "rotation: [.inf"), "polygon_from_camera.rotation[0]"},
      {"rotation_1e300", Edit(b, rot, "rotation: [1e300"), "polygon_from_camera.rotation[0]"},
      {"fx_nan", Edit(b, k, "fx_fy_cx_cy: [.nan"), "camera.fx_fy_cx_cy[0]"},
      {"fx_inf", Edit(b, k, "fx_fy_cx_cy: [.inf"), "camera.fx_fy_cx_cy[0]"},
      {"fx_1e300", Edit(b, k, "fx_fy_cx_cy: [1e300"), "camera: focal lengths"},
      {"distortion_nan", Edit(b, d, "distortion: [.nan"), "camera.distortion[0]"},
      {"distortion_inf", Edit(b, d, "distortion: [-.inf"), "camera.distortion[0]"},
      {"distortion_1e300", Edit(b, d, "distortion: [1e300"), "camera.distortion[0]"},
      {"camera_below_floor", Edit(b, tr, "translation: [1.26, 0.91, -2.0]"), "polygon_from_camera.translation[2]: the camera must be above the floor"},
      {"camera_on_floor", Edit(b, tr, "translation: [1.26, 0.91, 0]"), "polygon_from_camera.translation[2]"},
      // Everything else.
      {"translation_nan", Edit(b, tr, "translation: [.nan, 0.91, 2.0]"), "polygon_from_camera.translation[0]"},
      {"translation_far", Edit(b, tr, "translation: [1e9, 0.91, 2.0]"), "polygon_from_camera.translation[0]"},
      {"translation_short", Edit(b, tr, "translation: [1.26, 0.91]"), "polygon_from_camera.translation: expected 3 numbers"},
      {"rotation_not", Edit(b, rot, "rotation: [0.5"), "polygon_from_camera.rotation: is not a rotation"},
      {"rotation_text", Edit(b, rot, "rotation: [one"), "polygon_from_camera.rotation"},
      {"fx_negative", Edit(b, k, "fx_fy_cx_cy: [-711.8"), "camera: focal lengths"},
      {"fx_short", Edit(b, k + ", 711.11111111111109, 481.5881761945671, 271.3167409177463]", "fx_fy_cx_cy: [711.8, 711.1]"),
       "camera.fx_fy_cx_cy: expected 4 numbers"},
      {"cx_far", Edit(b, "481.5881761945671", "1e7"), "camera: principal point"},
      {"width_zero", Edit(b, "image_width: 960", "image_width: 0"), "camera.image_width: expected an integer in 1..16384"},
      {"width_huge", Edit(b, "image_width: 960", "image_width: 99999999999"), "camera.image_width"},
      {"height_negative", Edit(b, "image_height: 540", "image_height: -540"), "camera.image_height"},
      {"width_text", Edit(b, "image_width: 960", "image_width: wide"), "camera.image_width"},
      {"model_unknown", Edit(b, "model: pinhole", "model: mei"), "camera.model"},
      {"distortion_count", Edit(b, d, "distortion: [0.1, 0.2, -0.080000000000000002"), "camera: "},
      {"camera_missing", Edit(b, "\ncamera:\n", "\nkamera:\n"), "kamera: unknown key, did you mean camera?"},
      {"typo_translation", Edit(b, "translation:", "translaton:"), "polygon_from_camera.translaton: unknown key, did you mean translation?"},
      {"typo_fx", Edit(b, "fx_fy_cx_cy:", "fx_fy_cx_cz:"), "camera.fx_fy_cx_cz: unknown key, did you mean fx_fy_cx_cy?"},
      {"homography_nan", Edit(b, "polygon_from_image: [0.0027776453247249414", "polygon_from_image: [.nan"), "polygon_from_image[0]"},
      {"homography_zero", ReplaceLine(b, "polygon_from_image:", "polygon_from_image: [0, 0, 0, 0, 0, 0, 0, 0, 0]"),
       "polygon_from_image: is not an invertible homography"},
      {"tags_used_99999", Edit(b, "tags_used: [0,", "tags_used: [99999,"), "tags_used[0]"},
      {"tags_used_negative", Edit(b, "tags_used: [0,", "tags_used: [-1,"), "tags_used[0]"},
      {"residual_negative", Edit(b, "residual_px: 0.15633613644297645", "residual_px: -1"), "residual_px"},
      {"residual_inf", Edit(b, "residual_mm: 0.44790430911768753", "residual_mm: .inf"), "residual_mm"},
      {"name_empty", Edit(b, "name: zone1", "name: \"\""), "name: expected a name"},
      {"camera_scalar", b.substr(0, b.find("\ncamera:\n")) + "\ncamera: 5" + b.substr(b.find("\npolygon_from_camera:")),
       "camera: expected a map"},
  };
  for (auto& c : YamlGeneric(b)) cases.push_back(c);
  RunKind("zone", ".yaml", cases, [&](const std::string& p) { return Node(p, D("field.yaml"), "images:" + D("frames")); });
}

// calib zone reads the camera file first; a valid one gets as far as the blank image's missing tags.
std::string CalibZone(const std::string& camera, const std::string& field, const std::string& image, const std::string& out) {
  return Bin("birdseye-calib") + " zone --camera " + camera + " --field " + field + " --image " + image + " --out " + out;
}

TEST_F(BadInput, CameraFiles) {
  const std::string b = kCamera;
  const std::string k = "data: [711.8, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]";
  const std::string d = "data: [-0.08, 0.015, -0.0002, 0.0003, 0]";
  const std::string cv_base =
      "%YAML:1.0\n---\nimage_width: 960\nimage_height: 540\ndistortion_model: pinhole\n"
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 711.8, 0., 481.6, 0., 711.1, 271.3, 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.08, 0.015, 0., 0., 0. ]\n";
  std::vector<Case> cases = {
      {"fx_nan", Edit(b, k, "data: [.nan, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]"), "camera_matrix.data[0]"},
      {"fx_inf", Edit(b, k, "data: [.inf, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]"), "camera_matrix.data[0]"},
      {"fx_1e300", Edit(b, k, "data: [1e300, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]"), "camera_matrix.data: invalid camera: focal"},
      {"fx_negative", Edit(b, k, "data: [-711.8, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]"), "camera_matrix.data: invalid camera: focal"},
      {"fy_zero", Edit(b, k, "data: [711.8, 0, 481.6, 0, 0, 271.3, 0, 0, 1]"), "camera_matrix.data: invalid camera: focal"},
      {"cx_far", Edit(b, k, "data: [711.8, 0, 1e9, 0, 711.1, 271.3, 0, 0, 1]"), "camera_matrix.data: invalid camera: principal point"},
      {"k_short", Edit(b, k, "data: [711.8, 0, 481.6]"), "camera_matrix.data: expected 9 numbers"},
      {"k_text", Edit(b, k, "data: [focal, 0, 481.6, 0, 711.1, 271.3, 0, 0, 1]"), "camera_matrix.data: expected a list of numbers"},
      {"k_missing", Edit(b, "camera_matrix: {rows: 3, cols: 3, " + k + "}\n", ""), "camera_matrix.data"},
      {"d_nan", Edit(b, d, "data: [.nan, 0.015, -0.0002, 0.0003, 0]"), "distortion_coefficients.data[0]"},
      {"d_inf", Edit(b, d, "data: [-0.08, .inf, -0.0002, 0.0003, 0]"), "distortion_coefficients.data[1]"},
      {"d_1e300", Edit(b, d, "data: [1e300, 0.015, -0.0002, 0.0003, 0]"), "distortion_coefficients.data: invalid camera: distortion"},
      {"d_count", Edit(b, d, "data: [-0.08, 0.015, 0.1]"), "distortion_coefficients.data: invalid camera"},
      {"width_zero", Edit(b, "image_width: 960", "image_width: 0"), "image_width: expected an integer in 1..16384"},
      {"width_huge", Edit(b, "image_width: 960", "image_width: 99999999999"), "image_width"},
      {"height_negative", Edit(b, "image_height: 540", "image_height: -1"), "image_height"},
      {"height_fraction", Edit(b, "image_height: 540", "image_height: 540.5"), "image_height"},
      {"width_missing", Edit(b, "image_width: 960\n", ""), "image_width: missing"},
      {"model_unknown", Edit(b, "distortion_model: plumb_bob", "distortion_model: mei"), "distortion_model"},
      {"typo_matrix", Edit(b, "camera_matrix:", "camera_matirx:"), "camera_matirx: unknown key, did you mean camera_matrix?"},
      {"typo_rows", Edit(b, "{rows: 3, cols: 3, " + k, "{rwos: 3, cols: 3, " + k), "camera_matrix.rwos: unknown key, did you mean rows?"},
      {"projection_nan", Edit(b, "data: [711.8, 0, 481.6, 0, 0, 711.1", "data: [.nan, 0, 481.6, 0, 0, 711.1"), "projection_matrix.data[0]"},
      {"rectification_short", Edit(b, "data: [1, 0, 0, 0, 1, 0, 0, 0, 1]", "data: [1, 0, 0]"), "rectification_matrix.data"},
      {"matrix_scalar", Edit(b, "camera_matrix: {rows: 3, cols: 3, " + k + "}", "camera_matrix: 7"), "camera_matrix: expected a map"},
      // OpenCV FileStorage files.
      {"cv_fx_nan", Edit(cv_base, "[ 711.8,", "[ .nan,"), "camera_matrix: invalid camera: focal"},
      {"cv_fx_1e300", Edit(cv_base, "[ 711.8,", "[ 1e300,"), "camera_matrix: invalid camera: focal"},
      {"cv_d_nan", Edit(cv_base, "[ -0.08,", "[ .nan,"), "distortion_coefficients: invalid camera: distortion"},
      {"cv_width_huge", Edit(cv_base, "image_width: 960", "image_width: 1e300"), "image_width: expected an integer"},
      {"cv_width_negative", Edit(cv_base, "image_width: 960", "image_width: -960"), "image_width: expected an integer"},
      {"cv_width_text", Edit(cv_base, "image_width: 960", "image_width: \"wide\""), "image_width: expected an integer"},
      {"cv_k_2x2", Edit(cv_base, "rows: 3\n   cols: 3\n   dt: d\n   data: [ 711.8, 0., 481.6, 0., 711.1, 271.3, 0., 0., 1. ]",
                        "rows: 2\n   cols: 2\n   dt: d\n   data: [ 711.8, 0., 481.6, 0. ]"),
       "camera_matrix: expected a 3x3 matrix"},
      {"cv_no_height", Edit(cv_base, "image_height: 540\n", ""), "image_height: missing"},
      {"cv_truncated", cv_base.substr(0, cv_base.size() / 2), ""},
      {"cv_junk", "%YAML:1.0\n---\n" + Junk(7, 200), ""},
  };
  for (auto& c : YamlGeneric(b)) cases.push_back(c);
  const Outcome valid = Shell(CalibZone(D("camera.yaml"), D("field.yaml"), D("floor.png"), D("zone_out.yaml")));
  EXPECT_EQ(valid.output.find(D("camera.yaml") + ": "), std::string::npos) << "the valid camera is refused: " << valid.output;
  RunKind("camera", ".yaml", cases, [&](const std::string& p) { return CalibZone(p, D("field.yaml"), D("floor.png"), D("zone_out.yaml")); });
}

const char* kScene =
    "width: 960\nheight: 540\nmodel: pinhole\nhfov_deg: 70\ncamera_height: 2.2\ntilt_deg: 4\nfloor_tag_size: 0.12\n"
    "robot_tag_size: 0.1\nrobots: 2\nmax_speed: 1\nfps: 30\nseed: 1\nsupersample: 1\nblur_sigma_px: 0\nnoise_sigma: 0\n"
    "bumps:\n  - {t: 20, dx: 0.003, dpitch: 0.2}\n";

// Scene and world files share most keys; the mutations differ in the file's own ones.
std::vector<Case> SimCases(const std::string& b, bool world) {
  std::vector<Case> cases = {
      {"width_huge", Edit(b, "width: 960", "width: 99999999999"), "width"},
      {"width_small", Edit(b, "width: 960", "width: 10"), "width: expected an integer"},
      {"width_text", Edit(b, "width: 960", "width: wide"), "width"},
      {"height_negative", Edit(b, "height: 540", "height: -540"), "height"},
      {"camera_height_nan", Edit(b, "camera_height: 2.2", "camera_height: .nan"), "camera_height: expected a finite number"},
      {"camera_height_inf", Edit(b, "camera_height: 2.2", "camera_height: .inf"), "camera_height: expected a finite number"},
      {"camera_height_1e300", Edit(b, "camera_height: 2.2", "camera_height: 1e300"), "camera_height: expected a finite number"},
      {"camera_below_floor", Edit(b, "camera_height: 2.2", "camera_height: -2"), "camera_height: expected a finite number in (0.5, 20] m"},
      {"floor_tag_zero", Edit(b, "floor_tag_size: 0.12", "floor_tag_size: 0"), "floor_tag_size"},
      {"robot_tag_nan", Edit(b, "robot_tag_size: 0.1", "robot_tag_size: .nan"), "robot_tag_size"},
      {"robots_many", Edit(b, "robots: 2", "robots: 99999"), "robots: expected an integer in 0..20"},
      {"robots_negative", Edit(b, "robots: 2", "robots: -1"), "robots"},
      {"max_speed_inf", Edit(b, "max_speed: 1", "max_speed: .inf"), "max_speed"},
      {"max_speed_negative", Edit(b, "max_speed: 1", "max_speed: -1"), "max_speed"},
      {"fps_zero", Edit(b, "fps: 30", "fps: 0"), "fps: expected a finite number in (0, 1000] Hz"},
      {"fps_1e300", Edit(b, "fps: 30", "fps: 1e300"), "fps: expected a finite number"},
      {"seed_negative", Edit(b, "seed: 1", "seed: -1"), "seed"},
      {"seed_huge", Edit(b, "seed: 1", "seed: 99999999999"), "seed"},
      {"supersample_zero", Edit(b, "supersample: 1", "supersample: 0"), "supersample"},
      {"supersample_huge", Edit(b, "supersample: 1", "supersample: 1000"), "supersample"},
      {"blur_nan", Edit(b, "blur_sigma_px: 0", "blur_sigma_px: .nan"), "blur_sigma_px"},
      {"noise_negative", Edit(b, "noise_sigma: 0", "noise_sigma: -5"), "noise_sigma"},
      {"bump_t_negative", Edit(b, "{t: 20,", "{t: -1,"), "bumps[0].t"},
      {"bump_t_nan", Edit(b, "{t: 20,", "{t: .nan,"), "bumps[0].t"},
      {"bump_dx_1e300", Edit(b, "dx: 0.003", "dx: 1e300"), "bumps[0].dx"},
      {"bump_dpitch_inf", Edit(b, "dpitch: 0.2", "dpitch: .inf"), "bumps[0].dpitch"},
      {"bump_typo", Edit(b, "dpitch: 0.2", "dptich: 0.2"), "bumps[0].dptich: unknown key, did you mean dpitch?"},
      {"bump_not_map", Edit(b, "  - {t: 20,", "  - 20\n  - {t: 20,"), "bumps[0]: expected a map"},
      {"bumps_not_list", b.substr(0, b.find("bumps:")) + "bumps: 3\n", "bumps: expected a list"},
      {"typo_fps", Edit(b, "fps: 30", "fsp: 30"), "fsp: unknown key, did you mean fps?"},
  };
  if (world) {
    cases.push_back({"zones_x_zero", Edit(b, "zones_x: 2", "zones_x: 0"), "zones_x: expected an integer in 1..64"});
    cases.push_back({"zones_y_huge", Edit(b, "zones_y: 1", "zones_y: 99999999999"), "zones_y"});
    cases.push_back({"zone_width_nan", Edit(b, "zone_width: 2", "zone_width: .nan"), "zone_width"});
    cases.push_back({"overlap_too_big", Edit(b, "overlap: 0.5", "overlap: 5"), "overlap"});
    cases.push_back({"bump_zone_unknown", Edit(b, "zone: zone1", "zone: zone99"), "bumps[0].zone"});
    cases.push_back({"kind_other", Edit(b, "kind: world", "kind: galaxy"), "kind"});
  } else {
    cases.push_back({"hfov_180", Edit(b, "hfov_deg: 70", "hfov_deg: 180"), "hfov_deg"});
    cases.push_back({"hfov_nan", Edit(b, "hfov_deg: 70", "hfov_deg: .nan"), "hfov_deg"});
    cases.push_back({"tilt_90", Edit(b, "tilt_deg: 4", "tilt_deg: 90"), "tilt_deg"});
    cases.push_back({"model_unknown", Edit(b, "model: pinhole", "model: mei"), "model"});
    cases.push_back({"bump_zone_in_scene", Edit(b, "{t: 20,", "{t: 20, zone: zone1,"), "bumps[0].zone: unknown key"});
  }
  for (auto& c : YamlGeneric(b)) cases.push_back(c);
  return cases;
}

TEST_F(BadInput, SceneFiles) {
  Write(dir_ / "scene.yaml", kScene);
  const std::string source = "sim:" + D("scene.yaml") + "?frames=1";
  const Outcome valid = Shell(Node(D("zone.yaml"), D("field.yaml"), source));
  EXPECT_EQ(valid.output.find(D("scene.yaml") + ": "), std::string::npos) << "the valid scene is refused: " << valid.output;
  RunKind("scene", ".yaml", SimCases(kScene, false),
          [&](const std::string& p) { return Node(D("zone.yaml"), D("field.yaml"), "sim:" + p + "?frames=1"); });
}

TEST_F(BadInput, WorldFiles) {
  const std::string world =
      "kind: world\nzones_x: 2\nzones_y: 1\nzone_width: 2\noverlap: 0.5\n" + Edit(kScene, "{t: 20,", "{t: 20, zone: zone1,");
  std::string base = world;
  for (const char* key : {"model: pinhole\n", "hfov_deg: 70\n", "tilt_deg: 4\n"}) base = Edit(base, key, "");
  Write(dir_ / "world.yaml", base);
  const Outcome valid = Shell(Node(D("zone.yaml"), D("field.yaml"), "sim:" + D("world.yaml") + "?zone=zone1&frames=1"));
  EXPECT_EQ(valid.output.find(D("world.yaml") + ": "), std::string::npos) << "the valid world is refused: " << valid.output;
  RunKind("world", ".yaml", SimCases(base, true),
          [&](const std::string& p) { return Node(D("zone.yaml"), D("field.yaml"), "sim:" + p + "?zone=zone1&frames=1"); });
}

// Line-oriented files: mutations of one line, and of the whole file.
// cut_row: a row cut short, as a file truncated while written ends.
std::vector<Case> LineGeneric(const std::string& base, const std::string& cut_row) {
  return {
      {"empty", "", ""},
      {"comments_only", "# nothing here\n", ""},
      {"junk", Junk(3, 400), ""},
      {"junk_line", base + Junk(4, 80) + "\n", "line"},
      {"nul_line", base + std::string("1\0,2\n", 5), "line"},
      {"long_line", base + std::string(1000000, '9') + "\n", "line"},
      {"truncated", base + cut_row, "line"},
  };
}

TEST_F(BadInput, PositionsFiles) {
  const std::string& b = positions_;
  const std::string p1 = "p1,100,1.000,1.000,dispersed,,";
  auto row = [&](const std::string& to) { return Edit(b, p1, to); };
  std::vector<Case> cases = {
      {"tag_wraps", row("p1,99999999999,1.000,1.000,dispersed,,"), "column tag"},  // the issue's: once wrapped to a negative
      {"tag_587", row("p1,587,1.000,1.000,dispersed,,"), "column tag: expected a tag36h11 id"},
      {"tag_negative", row("p1,-1,1.000,1.000,dispersed,,"), "column tag"},
      {"tag_fraction", row("p1,100.5,1.000,1.000,dispersed,,"), "column tag"},
      {"tag_1e300", row("p1,1e300,1.000,1.000,dispersed,,"), "column tag"},
      {"tag_text", row("p1,hundred,1.000,1.000,dispersed,,"), "column tag"},
      {"tag_empty", row("p1,,1.000,1.000,dispersed,,"), "column tag"},
      {"x_nan", row("p1,100,nan,1.000,dispersed,,"), "column x"},
      {"x_inf", row("p1,100,inf,1.000,dispersed,,"), "column x"},
      {"x_1e300", row("p1,100,1e300,1.000,dispersed,,"), "column x"},
      {"x_1e999", row("p1,100,1e999,1.000,dispersed,,"), "column x"},
      {"y_negative_huge", row("p1,100,1.000,-1e9,dispersed,,"), "column y"},
      {"y_text", row("p1,100,1.000,one,dispersed,,"), "column y"},
      {"y_hex", row("p1,100,1.000,0x1p5000,dispersed,,"), "column y"},
      {"group_unknown", row("p1,100,1.000,1.000,middle,,"), "column group"},
      {"t_from_nan", row("p1,100,1.000,1.000,dispersed,nan,"), "column t_from"},
      {"t_to_text", row("p1,100,1.000,1.000,dispersed,,later"), "column t_to"},
      {"t_reversed", row("p1,100,1.000,1.000,dispersed,10,5"), "column t_to"},
      {"too_few", row("p1,100,1.000"), "line 6"},
      {"six_columns", row("p1,100,1.000,1.000,dispersed,1"), "line 6"},
      {"too_many", row("p1,100,1.000,1.000,dispersed,,,,,"), "line 6"},
      {"name_empty", row(",100,1.000,1.000,dispersed,,"), "column name"},
      {"name_long", row(std::string(200, 'n') + ",100,1.000,1.000,dispersed,,"), "column name"},
      {"semicolons", row("p1;100;1.000;1.000;dispersed;;"), "line 6"},
      {"header_only", "name,tag,x,y,group,t_from,t_to\n", "no positions"},
  };
  for (auto& c : LineGeneric(b, "p9,100")) cases.push_back(c);
  const std::string eval = Bin("birdseye-eval") + " static --input " + D("frames.jsonl") + " --positions ";
  Write(dir_ / "positions.csv", b);
  const Outcome valid = Shell(eval + D("positions.csv"));
  ASSERT_EQ(valid.status, 0) << valid.output;
  RunKind("positions", ".csv", cases, [&](const std::string& p) { return eval + p; });
}

std::string Lanes(const std::string& trajectory) {
  return Bin("birdseye-eval") + " lanes --field deploy/examples/field.yaml --robot r1=" + trajectory;
}

TEST_F(BadInput, TrajectoryCsvFiles) {
  const std::string b = "t,x,y,yaw\n0.0,0.5,0.5,0.0\n0.1,0.6,0.5,0.0\n0.2,0.7,0.5,0.0\n0.3,0.8,0.5,0.0\n";
  const std::string row = "0.1,0.6,0.5,0.0";
  auto edit = [&](const std::string& to) { return Edit(b, row, to); };
  std::vector<Case> cases = {
      {"t_nan", edit("nan,0.6,0.5,0.0"), "line 3 column t"},
      {"t_inf", edit("inf,0.6,0.5,0.0"), "line 3 column t"},
      {"t_1e300", edit("1e300,0.6,0.5,0.0"), "line 3 column t"},
      {"t_1e999", edit("1e999,0.6,0.5,0.0"), "line 3 column t"},
      {"t_text", edit("later,0.6,0.5,0.0"), "line 3 column t"},
      {"t_empty", edit(",0.6,0.5,0.0"), "line 3 column t"},
      {"x_nan", edit("0.1,nan,0.5,0.0"), "line 3 column x"},
      {"x_inf", edit("0.1,-inf,0.5,0.0"), "line 3 column x"},
      {"x_1e300", edit("0.1,1e300,0.5,0.0"), "line 3 column x"},
      {"x_huge", edit("0.1,1e5,0.5,0.0"), "line 3 column x"},
      {"x_text", edit("0.1,left,0.5,0.0"), "line 3 column x"},
      {"y_nan", edit("0.1,0.6,NaN,0.0"), "line 3 column y"},
      {"y_1e300", edit("0.1,0.6,-1e300,0.0"), "line 3 column y"},
      {"y_empty", edit("0.1,0.6,,0.0"), "line 3 column y"},
      {"yaw_nan", edit("0.1,0.6,0.5,nan"), "line 3 column yaw"},
      {"yaw_inf", edit("0.1,0.6,0.5,inf"), "line 3 column yaw"},
      {"yaw_1e300", edit("0.1,0.6,0.5,1e300"), "line 3 column yaw"},
      {"yaw_text", edit("0.1,0.6,0.5,north"), "line 3 column yaw"},
      {"too_few", edit("0.1,0.6,0.5"), "line 3: expected t,x,y,yaw"},
      {"one_cell", edit("0.1,"), "line 3"},
      {"spaces_inside", edit("0.1,0 .6,0.5,0.0"), "line 3 column x"},
      {"hex_float", edit("0.1,0x1p9999,0.5,0.0"), "line 3 column x"},
      {"second_header", edit("t,x,y,yaw"), "line 3 column t"},
      {"header_only", "t,x,y,yaw\n", "no poses"},
      {"semicolons", edit("0.1;0.6;0.5;0.0"), "line 3"},
  };
  for (auto& c : LineGeneric(b, "0.4,0.9")) cases.push_back(c);
  Write(dir_ / "trajectory.csv", b);
  const Outcome valid = Shell(Lanes(D("trajectory.csv")));
  ASSERT_EQ(valid.status, 0) << valid.output;
  RunKind("trajectory_csv", ".csv", cases, Lanes);
}

TEST_F(BadInput, TrajectoryTumFiles) {
  const std::string b = "0.0 0.5 0.5 0 0 0 0 1\n0.1 0.6 0.5 0 0 0 0 1\n0.2 0.7 0.5 0 0 0 0 1\n0.3 0.8 0.5 0 0 0 0 1\n";
  const std::string row = "0.1 0.6 0.5 0 0 0 0 1";
  auto edit = [&](const std::string& to) { return Edit(b, row, to); };
  std::vector<Case> cases = {
      {"t_nan", edit("nan 0.6 0.5 0 0 0 0 1"), "line 2 column t"},
      {"t_inf", edit("inf 0.6 0.5 0 0 0 0 1"), "line 2 column t"},
      {"t_1e300", edit("1e300 0.6 0.5 0 0 0 0 1"), "line 2 column t"},
      {"t_text", edit("later 0.6 0.5 0 0 0 0 1"), "line 2 column t"},
      {"x_nan", edit("0.1 nan 0.5 0 0 0 0 1"), "line 2 column x"},
      {"x_1e300", edit("0.1 1e300 0.5 0 0 0 0 1"), "line 2 column x"},
      {"x_1e999", edit("0.1 1e999 0.5 0 0 0 0 1"), "line 2 column x"},
      {"y_inf", edit("0.1 0.6 -inf 0 0 0 0 1"), "line 2 column y"},
      {"y_huge", edit("0.1 0.6 2e4 0 0 0 0 1"), "line 2 column y"},
      {"z_nan", edit("0.1 0.6 0.5 nan 0 0 0 1"), "line 2 column z"},
      {"z_1e300", edit("0.1 0.6 0.5 1e300 0 0 0 1"), "line 2 column z"},
      {"qx_nan", edit("0.1 0.6 0.5 0 nan 0 0 1"), "line 2 column qx"},
      {"qy_inf", edit("0.1 0.6 0.5 0 0 inf 0 1"), "line 2 column qy"},
      {"qz_text", edit("0.1 0.6 0.5 0 0 0 z 1"), "line 2 column qz"},
      {"qw_1e300", edit("0.1 0.6 0.5 0 0 0 0 1e300"), "line 2 columns qx qy qz qw"},
      {"q_zero", edit("0.1 0.6 0.5 0 0 0 0 0"), "line 2 columns qx qy qz qw: expected a unit quaternion"},
      {"q_long", edit("0.1 0.6 0.5 0 0 0 5 5"), "line 2 columns qx qy qz qw"},
      {"too_few", edit("0.1 0.6 0.5 0 0 0 0"), "line 2: expected 8 TUM columns"},
      {"three_columns", edit("0.1 0.6 0.5"), "line 2: expected 8 TUM columns"},
      {"one_column", edit("0.1"), "line 2"},
      {"hex_float", edit("0.1 0.6 0x1p9999 0 0 0 0 1"), "line 2 column y"},
      {"tabs_and_junk", edit("0.1\t0.6\t0.5\t0\t0\t0\t0\tone"), "line 2 column qw"},
      {"comma_mix", edit("0.1,0.6 0.5 0 0 0 0 1"), "line 2"},
      {"text_row_later", b + "timestamp tx ty tz qx qy qz qw\n", "line 5 column t"},
  };
  for (auto& c : LineGeneric(b, "0.4 0.9 0.5")) cases.push_back(c);
  Write(dir_ / "trajectory.tum", b);
  const Outcome valid = Shell(Lanes(D("trajectory.tum")));
  ASSERT_EQ(valid.status, 0) << valid.output;
  RunKind("trajectory_tum", ".tum", cases, Lanes);
}

void Be32(std::string* b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b->push_back(static_cast<char>(v >> s));
}

// A PNG signature and IHDR of w x h (no image data).
std::string PngHeader(uint32_t w, uint32_t h, uint32_t length = 13) {
  std::string b = "\x89PNG\r\n\x1a\n";
  Be32(&b, length);
  b += "IHDR";
  Be32(&b, w);
  Be32(&b, h);
  b += std::string("\x08\x00\x00\x00\x00", 5);
  Be32(&b, 0);
  return b;
}

std::string JpegSof(uint16_t w, uint16_t h) {
  std::string b = "\xFF\xD8\xFF\xC0";
  b += std::string("\x00\x11\x08", 3);
  b.push_back(static_cast<char>(h >> 8));
  b.push_back(static_cast<char>(h & 0xFF));
  b.push_back(static_cast<char>(w >> 8));
  b.push_back(static_cast<char>(w & 0xFF));
  b += std::string("\x01\x01\x11\x00", 4);
  return b;
}

std::string Bmp(int32_t w, int32_t h) {
  std::string b = "BM" + std::string(12, '\0');
  auto le32 = [&](uint32_t v) {
    for (int s = 0; s < 32; s += 8) b.push_back(static_cast<char>(v >> s));
  };
  le32(40);
  le32(static_cast<uint32_t>(w));
  le32(static_cast<uint32_t>(h));
  b += std::string("\x01\x00\x08\x00", 4);
  return b + std::string(24, '\0');
}

std::string Tiff(uint32_t w, uint32_t h, uint32_t ifd = 8) {
  std::string b = "II*";
  b.push_back('\0');
  auto le = [&](uint32_t v, int bytes) {
    for (int s = 0; s < 8 * bytes; s += 8) b.push_back(static_cast<char>(v >> s));
  };
  le(ifd, 4);
  le(2, 2);
  for (const auto& [tag, v] : {std::pair<uint32_t, uint32_t>{256, w}, {257, h}}) {
    le(tag, 2);
    le(4, 2);
    le(1, 4);
    le(v, 4);
  }
  return b;
}

TEST_F(BadInput, ImageFiles) {
  const std::string png = ReadFile(dir_ / "floor.png"), jpg = ReadFile(dir_ / "floor.jpg");
  ASSERT_GT(png.size(), 100u);
  std::string corrupt = png;
  for (size_t i = 60; i < corrupt.size(); i += 7) corrupt[i] = static_cast<char>(corrupt[i] ^ 0x5A);
  const std::vector<Case> cases = {
      {"png_20000x20000", PngHeader(20000, 20000), "exceeds the limit"},  // the issue's: once decoded into 460 MB
      {"png_65535x65535", PngHeader(65535, 65535), "exceeds the limit"},
      {"png_2g_wide", PngHeader(0x7FFFFFFF, 1), "exceeds the limit"},
      {"png_4g", PngHeader(0xFFFFFFFF, 0xFFFFFFFF), "exceeds the limit"},
      {"png_9000x9000", PngHeader(9000, 9000), "exceeds the limit"},
      {"png_zero_width", PngHeader(0, 540), "empty image"},
      {"png_zero_height", PngHeader(960, 0), "empty image"},
      {"png_bad_ihdr_length", PngHeader(960, 540, 99), "IHDR"},
      {"png_header_only", PngHeader(960, 540), "unreadable image"},
      {"png_signature_only", "\x89PNG\r\n\x1a\n", "IHDR"},
      {"png_truncated_half", png.substr(0, png.size() / 2), "unreadable image"},
      {"png_truncated_40", png.substr(0, 40), "unreadable image"},
      {"png_corrupt_data", corrupt, "unreadable image"},
      {"png_ihdr_then_junk", PngHeader(960, 540) + Junk(11, 500), "unreadable image"},
      {"jpeg_soi_only", "\xFF\xD8", "unreadable image"},
      {"jpeg_65535x65535", JpegSof(65535, 65535), "exceeds the limit"},
      {"jpeg_zero_size", JpegSof(0, 0), "empty image"},
      {"jpeg_sof_only", JpegSof(960, 540), "unreadable image"},
      {"jpeg_junk_marker", std::string("\xFF\xD8\x12\x34\x56", 5), "unreadable image"},
      {"jpeg_bad_length", std::string("\xFF\xD8\xFF\xE0\x00\x01", 6), "unreadable image"},
      {"jpeg_truncated_header", jpg.substr(0, 30), "unreadable image"},
      {"bmp_huge", Bmp(100000, 100000), "exceeds the limit"},
      {"bmp_top_down_huge", Bmp(30000, -30000), "exceeds the limit"},
      {"bmp_negative_width", Bmp(-960, 540), "unreadable image"},
      {"bmp_truncated", "BM\x01\x02", "unreadable image"},
      {"pgm_huge", "P5\n99999 99999\n255\n", "exceeds the limit"},
      {"pgm_no_size", "P5\n# only a comment\n", "unreadable image"},
      {"pgm_absurd_digits", "P5\n99999999999999999999 1\n255\n", "unreadable image"},
      {"pgm_truncated_data", "P5\n960 540\n255\n" + std::string(100, '\x80'), "unreadable image"},
      {"tiff_huge", Tiff(100000, 100000), "exceeds the limit"},
      {"tiff_ifd_past_end", Tiff(960, 540, 1u << 30), "unreadable image"},
      {"tiff_truncated", std::string("II*\0\x08\0\0\0", 8), "unreadable image"},
      {"gif", "GIF89a\x10\x00\x10\x00", "unreadable image"},
      {"empty", "", "unreadable image"},
      {"one_byte", "x", "unreadable image"},
      {"text", "this is not an image\n", "unreadable image"},
      {"junk_1", Junk(21, 1000), "unreadable image"},
      {"junk_2", Junk(22, 10000), "unreadable image"},
  };
  RunKind("image", ".png", cases, [&](const std::string& p) { return CalibZone(D("camera.yaml"), D("field.yaml"), p, D("zone_out.yaml")); });
}

}  // namespace
}  // namespace birdseye
