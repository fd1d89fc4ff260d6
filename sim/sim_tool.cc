#include "sim/sim_tool.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/geometry/camera_io.h"
#include "core/report/figures.h"
#include "core/report/table.h"
#include "core/util/config_error.h"
#include "core/util/delimited.h"
#include "core/util/number_lists.h"
#include "core/util/logging.h"
#include "core/util/statistics.h"
#include "core/util/tool_main.h"
#include "core/vision/zone.h"
#include "sim/scene.h"
#include "sim/sweep.h"
#include "sim/world.h"

namespace birdseye::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ZoneArgs {
  std::string out;                  // output folder
  ZoneSceneOptions scene;           // camera, tags, robots, rendering
  std::string model = "pinhole";    // lens model name, parsed into scene.model
  int frames = 60;                  // robot frames to render
  int views = 20;                   // calibration board views
  std::string board = "chessboard";  // chessboard or charuco
  int board_cols = 9, board_rows = 6;  // inner corners (charuco: squares)
  double board_square = 0.04;       // m
  // False with *why naming the option (the scene's own options through ZoneSceneOptions::Check).
  bool Check(std::string* why) const {
    auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
    if (frames < 0) return fail("--frames must not be negative, got " + std::to_string(frames));
    if (views < 0) return fail("--views must not be negative, got " + std::to_string(views));
    if (board != "chessboard" && board != "charuco") return fail("--board: expected chessboard or charuco, got '" + board + "'");
    if (board_cols < 2 || board_rows < 2) return fail("--board-cols and --board-rows must be at least 2");
    if (!(board_square > 0)) return fail("--board-square must be positive, m");
    return scene.Check(why);
  }
};

// The real-camera flags of `zone` and `world` (RenderOptions and the camera's readout time).
void AddCameraFlags(CLI::App* app, double* readout_time_s, RenderOptions* r) {
  app->add_option("--readout-time", *readout_time_s, "rolling shutter: row 0's exposure start to the last row's, s (0: global shutter)")
      ->capture_default_str();
  app->add_option("--exposure", r->exposure_s, "exposure time of every row, s (motion blur; 0: an instant)")->capture_default_str();
  app->add_option("--exposure-samples", r->exposure_samples, "instants averaged over a row's exposure (0: auto, 0.1 px steps)")
      ->capture_default_str();
  app->add_option("--jpeg", r->jpeg_quality, "JPEG quality of the frames, 1..100 (0: lossless)")->capture_default_str();
  app->add_option("--gain", r->gain, "analogue gain, 1..64: read and shot noise grow with it (0: no gain noise)")->capture_default_str();
  app->add_option("--read-noise", r->read_noise, "read noise at gain 1, grey levels")->capture_default_str();
  app->add_option("--full-well", r->full_well, "electrons at grey level 255 at gain 1 (shot noise)")->capture_default_str();
  app->add_option("--defocus", r->defocus_px, "defocus: disc PSF radius, px")->capture_default_str();
  app->add_option("--vignetting", r->vignetting, "cos^4 vignetting strength, 0..1")->capture_default_str();
  app->add_option("--tag-scale", r->tag_scale, "robots' tags printed at this factor of the field file's size")->capture_default_str();
  app->add_option("--tag-height-error", r->tag_height_error, "robots' tags this much higher than the field file says, m")
      ->capture_default_str();
  app->add_option("--tag-tilt", r->tag_tilt_deg, "robots' tags tilted about their x axis, degrees")->capture_default_str();
  app->add_option("--survey-sigma", r->survey_sigma, "floor tags drawn off their field-file positions by this sigma per axis, m")
      ->capture_default_str();
}

// The real-camera settings on one line, for the start-up echo.
std::string CameraEcho(double readout_time_s, const RenderOptions& r) {
  return report::Format("readout_time=%g exposure=%g exposure_samples=%d jpeg=%d gain=%g read_noise=%g full_well=%g defocus=%g "
                        "vignetting=%g tag_scale=%g tag_height_error=%g tag_tilt=%g survey_sigma=%g",
                        readout_time_s, r.exposure_s, r.exposure_samples, r.jpeg_quality, r.gain, r.read_noise, r.full_well,
                        r.defocus_px, r.vignetting, r.tag_scale, r.tag_height_error, r.tag_tilt_deg, r.survey_sigma);
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw util::ConfigError(path.string(), "", "cannot write image");
}

int RunZone(ZoneArgs a) {
  const auto model = geometry::ParseLensModel(a.model);
  if (!model) throw util::ConfigError("--model", "", "unknown lens model '" + a.model + "', expected pinhole or fisheye");
  a.scene.model = *model;
  std::string why;
  if (!a.Check(&why)) throw std::invalid_argument(why);
  BE_LOG_INFO("birdseye-sim: zone out={} width={} height={} model={} hfov_deg={} camera_height={} tilt_deg={} robots={} robot_tag={} "
              "floor_tag={} max_speed={} fps={} frames={} views={} board={} {}x{} square={} seed={} noise={} blur={} supersample={}",
              a.out, a.scene.width, a.scene.height, a.model, a.scene.hfov_deg, a.scene.camera_height, a.scene.tilt_deg, a.scene.robots,
              a.scene.robot_tag_size, a.scene.floor_tag_size, a.scene.max_speed, a.scene.fps, a.frames, a.views, a.board, a.board_cols,
              a.board_rows, a.board_square, a.scene.seed, a.scene.render.noise_sigma, a.scene.render.blur_sigma_px,
              a.scene.render.supersample);
  BE_LOG_INFO("birdseye-sim: zone camera {}", CameraEcho(a.scene.readout_time_s, a.scene.render));
  const fs::path out(a.out);
  fs::create_directories(out / "truth");
  fs::create_directories(out / "calib");
  fs::create_directories(out / "frames");
  const ZoneScene scene = MakeZoneScene(a.scene);
  SaveSceneOptions((out / "scene.yaml").string(), a.scene);
  field::SaveFieldLayout((out / "field.yaml").string(), scene.layout);
  geometry::SaveCamera((out / "truth" / "camera.yaml").string(), scene.camera, geometry::CameraFileFormat::kOpenCv);
  vision::Zone truth_zone;
  truth_zone.name = "truth";
  truth_zone.camera = scene.camera;
  truth_zone.polygon_from_camera = scene.polygon_from_camera;
  vision::SaveZone((out / "truth" / "zone.yaml").string(), truth_zone);

  BoardSpec board;
  board.kind = a.board == "charuco" ? BoardSpec::Kind::kCharuco : BoardSpec::Kind::kChessboard;
  board.cols = a.board_cols;
  board.rows = a.board_rows;
  board.square = a.board_square;
  board.marker = a.board_square * 0.5;
  const RayMap rays(scene.camera);
  const auto poses = BoardPoses(scene.camera, board, a.views, a.scene.seed + 17);
  for (size_t i = 0; i < poses.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "board_%03zu.png", i);
    WriteImage(out / "calib" / name, RenderBoardView(rays, poses[i], board, a.scene.render, 1000 + i));
    std::printf("\rcalibration views %zu/%zu", i + 1, poses.size());
    std::fflush(stdout);
  }
  std::printf("\n");
  const ZoneRenderer renderer(scene.camera, scene.polygon_from_camera, scene.layout, scene.options.render);
  WriteImage(out / "floor.png", renderer.Render(std::vector<RobotState>{}, 999));
  std::ofstream truth(out / "truth" / "robots.jsonl");
  for (int f = 0; f < a.frames; ++f) {
    const double t = f / a.scene.fps;
    const auto robots = RobotsAt(scene, t);
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%05d.png", f);
    // t is the start of row 0's exposure (the timing contract); the truth is at t.
    WriteImage(out / "frames" / name, renderer.Render([&scene](double at) { return RobotsAt(scene, at); }, t, f));
    json line{{"frame", f}, {"source", name}, {"t", t}, {"robots", json::array()}};
    for (const auto& r : robots) {
      line["robots"].push_back({{"robot", r.name}, {"x", r.x}, {"y", r.y}, {"yaw", r.yaw}, {"in_view", TagInView(scene, r)}});
    }
    truth << line.dump() << "\n";
    std::printf("\rframes %d/%d", f + 1, a.frames);
    std::fflush(stdout);
  }
  std::printf("\nwrote %s: scene.yaml field.yaml floor.png calib/ (%zu views) frames/ (%d) truth/\n", out.c_str(),
              poses.size(), a.frames);
  return 0;
}

// `birdseye-sim world`: the world file a node's sim: source reads (zone=zoneN picks a camera), its
// field file and each camera's true zone file.
int RunWorld(const WorldOptions& w, const std::string& out_dir) {
  std::string why;
  if (!w.Check(&why)) throw std::invalid_argument(why);
  BE_LOG_INFO("birdseye-sim: world out={} zones={}x{} width={} height={} camera_height={} robots={} max_speed={} fps={} seed={} "
              "noise={} blur={} supersample={} {}", out_dir, w.zones_x, w.zones_y, w.width, w.height, w.camera_height, w.robots,
              w.max_speed, w.fps, w.seed, w.render.noise_sigma, w.render.blur_sigma_px, w.render.supersample,
              CameraEcho(w.readout_time_s, w.render));
  const fs::path out(out_dir);
  fs::create_directories(out / "truth");
  const World world = MakeWorld(w);
  SaveWorldOptions((out / "world.yaml").string(), w);
  field::SaveFieldLayout((out / "field.yaml").string(), world.layout);
  for (const auto& cam : world.cameras) {
    vision::Zone zone;
    zone.name = cam.name;
    zone.camera = cam.camera;
    zone.polygon_from_camera = cam.polygon_from_camera;
    vision::SaveZone((out / "truth" / (cam.name + ".yaml")).string(), zone);
  }
  std::printf("wrote %s: world.yaml field.yaml truth/ (%zu true zone files); run a camera with birdseye-node --source "
              "sim:%s?zone=zone1\n", out_dir.c_str(), world.cameras.size(), (out / "world.yaml").c_str());
  return 0;
}

// Reads a JSON-lines file; throws ConfigError naming the line that does not parse.
std::vector<json> ReadJsonLines(const std::string& path) {
  util::DelimitedOptions options;
  options.split = util::Split::kNone;  // a JSON object per line
  options.comment = '\0';
  std::vector<json> lines;
  for (const auto& row : util::ReadDelimited(path, options).rows) {
    try {
      lines.push_back(json::parse(row.text));
    } catch (const json::exception& e) {
      throw util::ConfigError(path, row.Where(), std::string("not valid JSON: ") + e.what());
    }
  }
  return lines;
}

int RunScore(const std::string& truth_path, const std::string& detections_path, const std::string& json_out) {
  BE_LOG_INFO("birdseye-sim: score truth={} detections={} json={}", truth_path, detections_path, json_out.empty() ? "-" : json_out);
  const auto truth = ReadJsonLines(truth_path);
  const auto detections = ReadJsonLines(detections_path);
  std::map<std::string, json> by_source;
  for (const auto& d : detections) by_source[d.value("source", "")] = d;
  struct PerRobot {
    int in_view = 0, detected = 0;
    std::vector<double> errors_mm;
    double yaw_sum_deg = 0;
  };
  std::map<std::string, PerRobot> robots;
  for (const auto& t : truth) {
    const auto it = by_source.find(t.value("source", ""));
    for (const auto& r : t["robots"]) {
      if (!r.value("in_view", false)) continue;
      auto& pr = robots[r["robot"].get<std::string>()];
      ++pr.in_view;
      if (it == by_source.end()) continue;
      for (const auto& d : it->second["detections"]) {
        if (d.value("robot", "") != r["robot"].get<std::string>()) continue;
        ++pr.detected;
        pr.errors_mm.push_back(1000 * std::hypot(d["x"].get<double>() - r["x"].get<double>(),
                                                 d["y"].get<double>() - r["y"].get<double>()));
        pr.yaw_sum_deg += std::abs(geometry::WrapAngle(d["yaw"].get<double>() - r["yaw"].get<double>())) * 180 / M_PI;
        break;
      }
    }
  }
  json summary{{"robots", json::object()}};
  using report::Align;
  report::Table table({{"robot", "", Align::kLeft, 8}, {"in_view", "", Align::kRight, 8}, {"found", "", Align::kRight, 8},
                       {"mean_mm", "%.4f", Align::kRight, 10}, {"p95_mm", "%.4f", Align::kRight, 10},
                       {"max_mm", "%.4f", Align::kRight, 10}, {"yaw_deg", "%.4f", Align::kRight, 10}});
  std::vector<double> all;
  int in_view = 0, detected = 0;
  for (const auto& [name, pr] : robots) {
    const auto e = util::Summarise(pr.errors_mm);
    const double yaw = pr.errors_mm.empty() ? 0 : pr.yaw_sum_deg / pr.errors_mm.size();
    table.AddRow({name, pr.in_view, pr.detected, e.mean, e.p95, e.max, yaw});
    summary["robots"][name] = {{"in_view", pr.in_view}, {"detected", pr.detected}, {"mean_mm", e.mean}, {"p95_mm", e.p95},
                               {"max_mm", e.max}, {"mean_yaw_deg", yaw}};
    all.insert(all.end(), pr.errors_mm.begin(), pr.errors_mm.end());
    in_view += pr.in_view;
    detected += pr.detected;
  }
  const auto e = util::Summarise(all);
  std::printf("%s", table.ToText().c_str());
  std::printf("all: %d of %d robot poses in view detected (%.1f %%), mean error %.4f mm, p95 %.4f mm\n", detected,
              in_view, in_view ? 100.0 * detected / in_view : 0.0, e.mean, e.p95);
  summary["all"] = {{"in_view", in_view}, {"detected", detected}, {"mean_mm", e.mean}, {"p95_mm", e.p95}};
  if (!json_out.empty()) std::ofstream(json_out) << summary.dump(2) << "\n";
  return 0;
}

// "1280x720,1920x1080" -> pairs.
std::vector<std::pair<int, int>> ParseResolutions(const std::string& list) {
  std::vector<std::pair<int, int>> out;
  std::stringstream s(list);
  for (std::string r; std::getline(s, r, ',');) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(r.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
      throw util::ConfigError("--resolutions", list, "expected WIDTHxHEIGHT[,WIDTHxHEIGHT...], got '" + r + "'");
    }
    out.push_back({w, h});
  }
  return out;
}
int RunSweepTool(SweepOptions o, const std::string& resolutions, const std::string& tags, const std::string& model,
                 const std::string& out_dir) {
  if (!resolutions.empty()) o.resolutions = ParseResolutions(resolutions);
  if (!tags.empty()) o.tag_sizes = util::ParseNumberList("--tags", tags);
  const auto lens = geometry::ParseLensModel(model);
  if (!lens) throw util::ConfigError("--model", "", "unknown lens model '" + model + "', expected pinhole or fisheye");
  o.model = *lens;
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument(why);
  std::string res_list, tag_list;
  for (const auto& [w, h] : o.resolutions) res_list += (res_list.empty() ? "" : ",") + std::to_string(w) + "x" + std::to_string(h);
  for (double t : o.tag_sizes) tag_list += (tag_list.empty() ? "" : ",") + report::Format("%g", t);
  BE_LOG_INFO("birdseye-sim: sweep resolutions={} tags={} error_tag={} camera_height={} hfov_deg={} model={} tilt_deg={} robots={} "
              "frames={} blur={} noise={} supersample={} decimate={} seed={} out={}", res_list, tag_list, o.error_tag_size,
              o.camera_height, o.hfov_deg, model, o.tilt_deg, o.robots, o.frames, o.render.blur_sigma_px, o.render.noise_sigma,
              o.render.supersample, o.pipeline.detector.decimate, o.seed, out_dir.empty() ? "-" : out_dir);
  const auto r = RunSweep(o, [](int done, int total) { std::fprintf(stderr, "\rsweep: %d/%d cells", done, total); });
  std::fprintf(stderr, "\n");
  const std::string md = SweepMarkdown(r);
  std::printf("%s", md.c_str());
  if (out_dir.empty()) return 0;
  const fs::path out(out_dir);
  fs::create_directories(out);
  std::ofstream(out / "sweep.md") << md;
  std::ofstream(out / "sweep_cells.csv") << SweepCellsCsv(r);
  const auto bins = BinByEdge(r.trials, 2.0);
  std::ofstream(out / "detection_model.csv") << EdgeModelCsv(bins);
  // Figures: detection probability and error by pixels per tag edge; error by resolution.
  report::Figure f(900, 500, "Detection probability by shortest tag edge in the image", "shortest tag edge, px", "probability");
  double max_px = 10;
  for (const auto& b : bins) max_px = std::max(max_px, b.edge_px);
  f.SetRange(0, std::min(max_px, 120.0) + 2, 0, 1.05);
  std::vector<cv::Point2d> curve;
  for (const auto& b : bins) curve.push_back({b.edge_px, double(b.detected) / b.trials});
  f.Line(curve, report::kBlue, 2);
  f.Points(curve, report::kBlue, 3);
  if (!f.Save((out / "sweep_detection.png").string(), &why)) throw util::ConfigError("figure", "", why);
  report::Figure e(900, 500, "Mean position error by image width (tag " + std::to_string(int(std::lround(1000 * o.error_tag_size))) + " mm)",
                   "image width, px", "mean error, mm");
  std::vector<cv::Point2d> ours, pub;
  for (const auto& [w, h] : o.resolutions) {
    if (const auto* c = r.Find(w, h, o.error_tag_size); c && c->detected) ours.push_back({double(w), 1000 * c->mean_error});
    const double px = PublishedErrorX(w, h), py = PublishedErrorY(w, h);
    if (px >= 0) pub.push_back({double(w), 1000 * std::hypot(px, py)});
  }
  std::vector<cv::Point2d> all = ours;
  all.insert(all.end(), pub.begin(), pub.end());
  all.push_back({0, 0});
  e.FitRange(all, 0.08);
  std::sort(ours.begin(), ours.end(), [](auto& a, auto& b) { return a.x < b.x; });
  std::sort(pub.begin(), pub.end(), [](auto& a, auto& b) { return a.x < b.x; });
  e.Line(ours, report::kBlue, 2);
  e.Points(ours, report::kBlue, 4);
  e.Line(pub, report::kOrange, 2);
  e.Points(pub, report::kOrange, 4);
  e.Legend({{"birdseye (simulated)", report::kBlue}, {"published, |(x, y)| of Table II", report::kOrange}});
  if (!e.Save((out / "sweep_error.png").string(), &why)) throw util::ConfigError("figure", "", why);
  std::printf("wrote %s: sweep.md, sweep_cells.csv, detection_model.csv (for birdseye-plan --model), sweep_detection.png, "
              "sweep_error.png\n", out_dir.c_str());
  return 0;
}

}  // namespace

int RunSimTool(int argc, char** argv) {
  CLI::App app{"birdseye-sim: exact simulated zones (camera, floor tags, robots, calibration boards)"};
  app.require_subcommand(1);
  app.fallthrough();  // --log-level also after the subcommand
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();

  ZoneArgs z;
  auto* zone = app.add_subcommand("zone", "render one zone: calibration views, a floor view, robot frames and truth");
  zone->add_option("--out", z.out, "output folder")->required();
  zone->add_option("--width", z.scene.width, "image width, px")->capture_default_str();
  zone->add_option("--height", z.scene.height, "image height, px")->capture_default_str();
  zone->add_option("--model", z.model, "lens model: pinhole or fisheye")->capture_default_str();
  zone->add_option("--hfov", z.scene.hfov_deg, "horizontal field of view, degrees")->capture_default_str();
  zone->add_option("--camera-height", z.scene.camera_height, "camera above the floor, m")->capture_default_str();
  zone->add_option("--tilt", z.scene.tilt_deg, "camera tilt from nadir, degrees")->capture_default_str();
  zone->add_option("--robots", z.scene.robots, "robots r1..rN (heights 0.08..0.20 m)")->capture_default_str();
  zone->add_option("--robot-tag", z.scene.robot_tag_size, "robot tag size, m")->capture_default_str();
  zone->add_option("--floor-tag", z.scene.floor_tag_size, "floor tag size, m")->capture_default_str();
  zone->add_option("--max-speed", z.scene.max_speed, "fastest robot, m/s")->capture_default_str();
  zone->add_option("--fps", z.scene.fps, "frame rate, Hz")->capture_default_str();
  zone->add_option("--frames", z.frames, "robot frames to render")->capture_default_str();
  zone->add_option("--views", z.views, "calibration board views")->capture_default_str();
  zone->add_option("--board", z.board, "chessboard or charuco")->capture_default_str();
  zone->add_option("--board-cols", z.board_cols, "chessboard inner corners (charuco: squares) across")->capture_default_str();
  zone->add_option("--board-rows", z.board_rows, "chessboard inner corners (charuco: squares) down")->capture_default_str();
  zone->add_option("--board-square", z.board_square, "board square, m")->capture_default_str();
  zone->add_option("--seed", z.scene.seed, "mounting jitter and noise seed")->capture_default_str();
  zone->add_option("--noise", z.scene.render.noise_sigma, "Gaussian noise, grey levels")->capture_default_str();
  zone->add_option("--blur", z.scene.render.blur_sigma_px, "Gaussian blur, px")->capture_default_str();
  zone->add_option("--supersample", z.scene.render.supersample, "samples per pixel per axis")->capture_default_str();
  AddCameraFlags(zone, &z.scene.readout_time_s, &z.scene.render);

  WorldOptions w;
  std::string world_out;
  auto* world = app.add_subcommand("world", "write a multi-zone world file (world.yaml, as birdseye-demo runs) and its field.yaml");
  world->add_option("--out", world_out, "output folder")->required();
  world->add_option("--zones-x", w.zones_x, "cameras along x")->capture_default_str();
  world->add_option("--zones-y", w.zones_y, "cameras along y")->capture_default_str();
  world->add_option("--width", w.width, "image width, px")->capture_default_str();
  world->add_option("--height", w.height, "image height, px")->capture_default_str();
  world->add_option("--camera-height", w.camera_height, "cameras above the floor, m")->capture_default_str();
  world->add_option("--robots", w.robots, "robots r1..rN")->capture_default_str();
  world->add_option("--max-speed", w.max_speed, "fastest robot, m/s")->capture_default_str();
  world->add_option("--fps", w.fps, "frame rate, Hz")->capture_default_str();
  world->add_option("--seed", w.seed, "mounting jitter and noise seed")->capture_default_str();
  world->add_option("--noise", w.render.noise_sigma, "Gaussian noise, grey levels")->capture_default_str();
  world->add_option("--blur", w.render.blur_sigma_px, "Gaussian blur, px")->capture_default_str();
  world->add_option("--supersample", w.render.supersample, "samples per pixel per axis")->capture_default_str();
  AddCameraFlags(world, &w.readout_time_s, &w.render);

  std::string truth, detections, json_out;
  auto* score = app.add_subcommand("score", "compare birdseye-node JSON lines with a simulated zone's truth");
  score->add_option("--truth", truth, "truth/robots.jsonl from birdseye-sim zone")->required();
  score->add_option("--detections", detections, "birdseye-node --output jsonl file")->required();
  score->add_option("--json", json_out, "also write the figures as JSON here");

  SweepOptions sw;
  std::string sw_res, sw_tags, sw_model = "pinhole", sw_out;
  auto* sweep = app.add_subcommand("sweep", "error vs resolution and detection probability vs tag size x resolution "
                                            "(Tables II and III of the published system, beside its figures)");
  sweep->add_option("--resolutions", sw_res, "WIDTHxHEIGHT list (default 3840x2160 ... 1024x576, the paper's seven)");
  sweep->add_option("--tags", sw_tags, "tag sizes, m (default 0.16,0.13,0.09,0.065,0.055)");
  sweep->add_option("--error-tag", sw.error_tag_size, "tag size of the error table, m")->capture_default_str();
  sweep->add_option("--camera-height", sw.camera_height, "camera above the floor, m")->capture_default_str();
  sweep->add_option("--hfov", sw.hfov_deg, "horizontal field of view, degrees")->capture_default_str();
  sweep->add_option("--model", sw_model, "lens model: pinhole or fisheye")->capture_default_str();
  sweep->add_option("--tilt", sw.tilt_deg, "camera tilt from nadir, degrees")->capture_default_str();
  sweep->add_option("--robots", sw.robots, "robots per frame")->capture_default_str();
  sweep->add_option("--frames", sw.frames, "frames per cell")->capture_default_str();
  sweep->add_option("--blur", sw.render.blur_sigma_px, "Gaussian blur, px")->capture_default_str();
  sweep->add_option("--noise", sw.render.noise_sigma, "Gaussian noise, grey levels")->capture_default_str();
  sweep->add_option("--supersample", sw.render.supersample, "samples per pixel per axis")->capture_default_str();
  sweep->add_option("--decimate", sw.pipeline.detector.decimate, "libapriltag quad_decimate")->capture_default_str();
  sweep->add_option("--seed", sw.seed, "mounting jitter and noise seed")->capture_default_str();
  sweep->add_option("--out", sw_out, "folder for sweep.md, CSVs and figures");

  return util::RunTool(app, argc, argv, "birdseye-sim", log_level, [&] {
    if (*zone) return RunZone(z);
    if (*sweep) return RunSweepTool(sw, sw_res, sw_tags, sw_model, sw_out);
    if (*world) return RunWorld(w, world_out);
    return RunScore(truth, detections, json_out);
  });
}

}  // namespace birdseye::sim
