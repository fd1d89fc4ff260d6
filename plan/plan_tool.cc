// birdseye-plan's command line.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "core/geometry/camera_io.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/tool_main.h"
#include "plan/plan_tool.h"
#include "plan/planner.h"

namespace birdseye::plan {

int RunPlan(int argc, char** argv) {
  CLI::App app{"birdseye-plan: cameras for a room (grid, overlap, pixels per tag, predicted detection and error, cost)"};
  PlanInput in;
  std::string room = "6x4", resolution = "1280x720", lens = "pinhole", camera_file, model_file, out, log_level = "info";
  double hfov = 70;
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  app.add_option("--room", room, "room size WIDTHxLENGTH, m")->capture_default_str();
  app.add_option("--camera-height", in.camera_height, "lens above the floor, m")->capture_default_str();
  app.add_option("--hfov", hfov, "horizontal field of view, degrees")->capture_default_str();
  app.add_option("--lens", lens, "pinhole or fisheye (equidistant)")->capture_default_str();
  app.add_option("--resolution", resolution, "image size WIDTHxHEIGHT, px")->capture_default_str();
  app.add_option("--camera", camera_file, "a calibrated camera file instead of --hfov/--lens/--resolution");
  app.add_option("--tag", in.tag_size, "robot tag size (black square), m")->capture_default_str();
  app.add_option("--tag-height", in.tag_height, "robot tags above the floor, m")->capture_default_str();
  app.add_option("--overlap", in.overlap, "least overlap of neighbouring usable regions, m (-1: half a tag diagonal)")->capture_default_str();
  app.add_option("--price", in.camera_price, "price of one zone (camera + computer)")->capture_default_str();
  app.add_option("--min-probability", in.min_probability, "a camera is used where tags are detected at least this often")
      ->capture_default_str();
  app.add_option("--model", model_file, "detection model CSV from birdseye-sim sweep --out DIR (DIR/detection_model.csv)");
  app.add_option("--out", out, "folder for plan.md, cameras.csv and coverage.png");
  return util::RunTool(app, argc, argv, "birdseye-plan", log_level, [&] {
    char x = 0, extra = 0;
    if (std::sscanf(room.c_str(), "%lf%c%lf%c", &in.room_width, &x, &in.room_length, &extra) != 3 || x != 'x') {
      throw util::ConfigError("--room", room, "expected WIDTHxLENGTH in metres, e.g. 6x4");
    }
    std::string camera_description = camera_file;
    if (!camera_file.empty()) {
      in.camera = geometry::LoadCamera(camera_file);
    } else {
      int w = 0, h = 0;
      if (std::sscanf(resolution.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x') {
        throw util::ConfigError("--resolution", resolution, "expected WIDTHxHEIGHT in pixels, e.g. 1280x720");
      }
      const auto model = geometry::ParseLensModel(lens);
      if (!model) throw util::ConfigError("--lens", lens, "expected pinhole or fisheye");
      if (!(hfov > 5 && hfov < (*model == geometry::LensModel::kPinhole ? 150 : 220))) {
        throw util::ConfigError("--hfov", std::to_string(hfov), "out of range for this lens");
      }
      in.camera = MakeCamera(*model, w, h, hfov);
      std::ostringstream d;
      d << lens << " " << resolution << " hfov " << hfov;
      camera_description = d.str();
    }
    std::string why;
    if (!in.Check(&why)) throw std::invalid_argument(why);
    BE_LOG_INFO("birdseye-plan: room={}x{} camera_height={} tag={} tag_height={} overlap={} price={} min_probability={} camera={} "
                "model={} out={}", in.room_width, in.room_length, in.camera_height, in.tag_size, in.tag_height, in.overlap,
                in.camera_price, in.min_probability, camera_description, model_file.empty() ? "(built in)" : model_file,
                out.empty() ? "-" : out);
    const DetectionModel model = model_file.empty() ? DefaultDetectionModel() : LoadDetectionModel(model_file);
    const Plan p = MakePlan(in, model);
    const std::string md = PlanMarkdown(p, model);
    std::printf("%s", md.c_str());
    if (!out.empty()) {
      std::filesystem::create_directories(out);
      std::ofstream(std::filesystem::path(out) / "plan.md") << md;
      std::ofstream(std::filesystem::path(out) / "cameras.csv") << CamerasCsv(p);
      if (!CoverageFigure(p, (std::filesystem::path(out) / "coverage.png").string(), &why)) throw util::ConfigError("figure", "", why);
      std::printf("wrote %s: plan.md, cameras.csv, coverage.png\n", out.c_str());
    }
    return 0;
  });
}

}  // namespace birdseye::plan
