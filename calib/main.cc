// birdseye-calib: camera intrinsics from board views (capture: picked live from a node), zone
// registration from a floor image or live frames, and the floor survey.
// Flags -> IntrinsicsOptions / ZoneOptions -> RunIntrinsics / RunZone (calib/commands.h).
#include <cstdio>
#include <exception>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "calib/capture.h"
#include "calib/commands.h"
#include "core/util/tool_main.h"

namespace {

// The board flags `intrinsics` and `capture` share.
void AddBoardFlags(CLI::App* command, std::string* board, std::string* dictionary, birdseye::calib::BoardOptions* geometry) {
  command->add_option("--board", *board, "chessboard or charuco")->capture_default_str();
  command->add_option("--cols", geometry->cols, "chessboard: inner corners across; charuco: squares across")->capture_default_str();
  command->add_option("--rows", geometry->rows, "chessboard: inner corners down; charuco: squares down")->capture_default_str();
  command->add_option("--square", geometry->square, "square edge, m")->capture_default_str();
  command->add_option("--marker", geometry->marker, "charuco marker edge, m")->capture_default_str();
  command->add_option("--dictionary", *dictionary, "charuco ArUco dictionary")->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace birdseye;
  CLI::App app{"birdseye-calib: camera intrinsics and zone registration"};
  app.require_subcommand(1);
  app.fallthrough();  // --log-level before or after the command
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();

  calib::IntrinsicsOptions io;
  auto* intr = app.add_subcommand("intrinsics", "calibrate a camera from board views");
  intr->add_option("--images", io.images, "folder of board views")->required();
  AddBoardFlags(intr, &io.board, &io.dictionary, &io.board_geometry);
  intr->add_option("--model", io.model, "pinhole or fisheye")->capture_default_str();
  intr->add_option("--format", io.format, "camera file format: opencv or ros")->capture_default_str();
  intr->add_option("--readout-time", io.readout_time_s, "rolling-shutter readout (first row's exposure start to the last row's) stored as readout_time, s (0..1; 0: global shutter)")->capture_default_str();
  intr->add_option("--out", io.out, "camera file to write")->required();

  calib::ZoneOptions zo;
  auto* zone = app.add_subcommand("zone", "register a camera to the polygon from the floor tags it sees");
  zone->add_option("--camera", zo.camera, "camera file (OpenCV or ROS YAML)")->required();
  zone->add_option("--field", zo.field, "field layout YAML")->required();
  zone->add_option("--image", zo.image, "image of the floor from this camera (or --node)");
  zone->add_option("--node", zo.node, "take live frames from this node's --serve endpoint instead, e.g. tcp://pi-zone3:5560");
  zone->add_option("--frames", zo.frames, "live frames pooled with --node (1..1000)")->capture_default_str();
  zone->add_option("--timeout", zo.timeout_s, "longest wait for one frame from --node, s")->capture_default_str();
  zone->add_option("--out", zo.out, "zone file to write")->required();
  zone->add_option("--overlay", zo.overlay, "also write an overlay image of the reprojected layout");
  zone->add_option("--name", zo.calib.name, "zone name")->capture_default_str();
  zone->add_option("--inlier-px", zo.calib.registration.inlier_px, "tag inlier threshold, px")->capture_default_str();
  zone->add_option("--decimate", zo.calib.detector.decimate, "libapriltag quad_decimate")->capture_default_str();
  zone->add_option("--refine-lens", zo.refine_lens, "refine the lens with the pose from the tags: auto (when held-out tags gain), on, off")
      ->capture_default_str();
  zone->add_option("--focal-sigma", zo.calib.lens.focal_sigma, "prior 1 sigma of fx, fy, fraction of f (0: held)")->capture_default_str();
  zone->add_option("--centre-sigma", zo.calib.lens.centre_sigma_px, "prior 1 sigma of cx, cy, px (0: held)")->capture_default_str();

  calib::SurveyCommandOptions so;
  auto* survey = app.add_subcommand("survey", "solve every floor tag and camera pose from the zones' views and a few surveyed tags");
  survey->add_option("--field", so.field, "field layout YAML (tags may be surveyed: false)")->required();
  survey->add_option("--zones", so.zones, "zone files, comma-separated")->required();
  survey->add_option("--images", so.images, "per zone, an image or a folder of frames, comma-separated (or --node)");
  survey->add_option("--node", so.node, "per zone, its node's --serve endpoint, comma-separated: take live frames instead of --images");
  survey->add_option("--frames", so.frames, "live frames taken from each --node (1..1000)")->capture_default_str();
  survey->add_option("--timeout", so.timeout_s, "longest wait for one frame from a --node, s")->capture_default_str();
  survey->add_option("--anchors", so.anchors, "tag ids held fixed, comma-separated (default: every surveyed tag)");
  survey->add_option("--distances", so.distances, "file of 'ID ID METRES [SIGMA_M]' lines between tag centres");
  survey->add_option("--out", so.out, "surveyed field file to write")->required();
  survey->add_option("--zones-out", so.zones_out, "folder for the zone files re-registered on the surveyed field");
  survey->add_option("--huber-px", so.survey.huber_px, "corner residual where the robust loss turns linear, px")->capture_default_str();
  survey->add_option("--flag-mm", so.survey.flag_min_mm, "least disagreement that flags a surveyed tag, mm")->capture_default_str();
  survey->add_option("--decimate", so.detector.decimate, "libapriltag quad_decimate")->capture_default_str();

  calib::CaptureOptions co;
  auto* capture = app.add_subcommand("capture", "keep board views from a node's live camera for intrinsics "
                                                 "(Ctrl-C stops, keeping the views so far; exit 0)");
  capture->add_option("--node", co.node, "the node's --serve endpoint, e.g. tcp://pi-zone3:5560")->required();
  AddBoardFlags(capture, &co.board, &co.dictionary, &co.board_geometry);
  capture->add_option("--out", co.out, "folder for view_NNN.png")->required();
  capture->add_option("--count", co.select.count, "stop after this many views")->capture_default_str();
  capture->add_option("--cell-grid", co.cell_grid, "coverage grid, COLSxROWS image cells")->capture_default_str();
  capture->add_option("--still-px", co.select.still_px, "RMS corner motion between frames that still counts as held, px")->capture_default_str();
  capture->add_option("--timeout", co.timeout_s, "give up when the node sends no frame for this long, s")->capture_default_str();

  return util::RunTool(app, argc, argv, "birdseye-calib", log_level, [&] {
    if (*intr) return calib::RunIntrinsics(io);
    if (*survey) return calib::RunSurvey(so);
    if (*capture) return calib::RunCapture(co);
    return calib::RunZone(zo);
  });
}
