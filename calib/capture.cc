#include "calib/capture.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "calib/commands.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/service.h"
#include "remote/camera_client.h"

namespace birdseye::calib {
namespace {

namespace fs = std::filesystem;

bool IsViewFile(const fs::path& p) { return p.filename().string().rfind("view_", 0) == 0 && p.extension() == ".png"; }

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// Writes the PNG to path + ".part" and renames it into place, so a view on disk is always whole
// (a kill mid-write leaves only the .part file, which no one reads).
void WriteWhole(const std::string& path, const cv::Mat& gray) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", gray, png)) throw util::ConfigError(path, "", "--out: cannot encode the view");
  const std::string part = path + ".part";
  {
    std::ofstream file(part, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    if (!file.flush()) throw util::ConfigError(path, "", "--out: cannot write the view");
  }
  std::error_code ec;
  fs::rename(part, path, ec);
  if (ec) throw util::ConfigError(path, "", "--out: cannot write the view: " + ec.message());
}

}  // namespace

bool CaptureOptions::Check(std::string* why) const {
  auto fail = [why](const std::string& reason) { return util::Reject(why, reason); };
  if (node.rfind("tcp://", 0) != 0 || node.size() <= 6) return fail("--node: expected the node's camera service as tcp://HOST:PORT (birdseye-node --serve), got '" + node + "'");
  if (out.empty()) return fail("--out must name the folder for the views");
  if (!(timeout_s > 0 && timeout_s <= 3600)) return fail("--timeout: expected (0, 3600] s");
  if (!CheckBoardFlags(board, dictionary, board_geometry, why)) return false;
  ViewSelectorOptions s = select;
  if (!ParseCellGrid(cell_grid, &s.grid_cols, &s.grid_rows, why)) return false;
  return s.Check(why);
}

ViewSelectorOptions SelectorFor(const CaptureOptions& o) {
  ViewSelectorOptions s = o.select;
  std::string why;
  ParseCellGrid(o.cell_grid, &s.grid_cols, &s.grid_rows, &why);
  return s;
}

std::string ToString(const CaptureOptions& o) {
  std::ostringstream s;
  s << "node=" << o.node << " out=" << o.out << " board=" << o.board << " cols=" << o.board_geometry.cols
    << " rows=" << o.board_geometry.rows << " square=" << o.board_geometry.square;
  if (o.board == "charuco") s << " marker=" << o.board_geometry.marker << " dictionary=" << o.dictionary;
  s << " count=" << o.select.count << " cell-grid=" << o.cell_grid << " still-px=" << o.select.still_px << " timeout=" << o.timeout_s;
  return s.str();
}

std::string IntrinsicsCommand(const CaptureOptions& o) {
  std::ostringstream s;
  s << "birdseye-calib intrinsics --images " << o.out << " --board " << o.board << " --cols " << o.board_geometry.cols << " --rows "
    << o.board_geometry.rows << " --square " << o.board_geometry.square;
  if (o.board == "charuco") s << " --marker " << o.board_geometry.marker << " --dictionary " << o.dictionary;
  s << " --out camera.yaml";
  return s.str();
}

CaptureResult CaptureViews(const CaptureOptions& o, const FrameGrabber& grab, std::FILE* progress, bool ansi,
                           const std::function<bool()>& keep_going) {
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (!fs::is_directory(o.out)) throw util::ConfigError(o.out, "", "--out: cannot make the folder" + (ec ? ": " + ec.message() : ""));
  for (const auto& e : fs::directory_iterator(o.out)) {
    if (IsViewFile(e.path())) {
      throw util::ConfigError(o.out, "", "--out already holds views (" + e.path().filename().string() +
                                             "); give an empty folder so the coverage starts from nothing");
    }
  }
  const BoardOptions board = BoardFromFlags(o.board, o.dictionary, o.board_geometry);
  const ViewSelectorOptions select = SelectorFor(o);
  CaptureResult result;
  std::unique_ptr<ViewSelector> selector;
  cv::Size size;
  uint64_t seq = 0;
  int drawn = 0;  // lines of the live block to redraw (ansi)
  int wrong_size = 0;
  while (!(selector && selector->done()) && (!keep_going || keep_going())) {
    std::string why;
    auto frame = grab(seq, &why);
    if (!frame && keep_going && !keep_going()) break;  // stopped while waiting (Ctrl-C)
    if (!frame) throw util::ConfigError("--node", "", why);  // why names the endpoint
    seq = frame->seq;
    ++result.frames;
    if (frame->gray.empty() || frame->gray.type() != CV_8UC1) {
      BE_LOG_WARN("birdseye-calib capture: {}: frame {} is not an 8-bit grey image; skipped", o.node, seq);
      continue;
    }
    if (!selector) {
      size = frame->gray.size();
      selector = std::make_unique<ViewSelector>(select, size);
    } else if (frame->gray.size() != size) {
      if (wrong_size++ == 0) {
        BE_LOG_WARN("birdseye-calib capture: {}: frame {} is {}x{}, not {}x{} as the first; such frames are skipped", o.node, seq,
                    frame->gray.cols, frame->gray.rows, size.width, size.height);
      }
      continue;
    }
    std::string no_board;
    const auto corners = DetectBoard(frame->gray, board, &no_board);
    const ViewVerdict v = selector->Feed(corners);
    std::string kept_line;
    if (v.keep()) {
      char name[32];
      std::snprintf(name, sizeof(name), "view_%03d.png", selector->kept());
      const std::string path = (fs::path(o.out) / name).string();
      WriteWhole(path, frame->gray);
      result.files.push_back(path);
      result.seqs.push_back(seq);
      kept_line = std::string(name) + " (frame " + std::to_string(seq) + "): " + v.reason + "\n";
    }
    const std::string status = "frame " + std::to_string(seq) + ": " + (corners ? v.reason : "no board: " + no_board) + "\n";
    if (ansi) {
      if (drawn > 0) std::fprintf(progress, "\x1b[%dA\x1b[J", drawn);
      std::fputs(kept_line.c_str(), progress);
      const std::string block = status + selector->CoverageText(corners);
      std::fputs(block.c_str(), progress);
      drawn = Lines(block);
    } else if (v.keep()) {
      std::fputs(kept_line.c_str(), progress);
      std::fputs(selector->CoverageText().c_str(), progress);
    } else if (result.frames % 30 == 0) {
      std::fputs(status.c_str(), progress);
    }
    std::fflush(progress);
  }
  result.done = selector && selector->done();
  result.coverage = selector ? selector->CoverageText() : "";
  return result;
}

int RunCapture(const CaptureOptions& o) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument(why);
  BE_LOG_INFO("birdseye-calib capture: {}", ToString(o));
  remote::CameraClientOptions co;
  co.endpoint = o.node;
  co.timeout_s = o.timeout_s;
  if (!co.Check(&why)) throw std::invalid_argument(why);
  remote::CameraClient client(co);
  // Ctrl-C (or SIGTERM) stops the capture between frames: the views written so far stay, the
  // coverage is printed and the tool exits 0. A grab it cuts short (ZeroMQ's poll interrupted)
  // is no error then.
  util::InstallStopSignals();
  const FrameGrabber grab = [&client](uint64_t after_seq, std::string* reason) -> std::optional<GrabbedFrame> {
    try {
      auto f = client.Grab(after_seq, reason);
      if (!f) return std::nullopt;
      return GrabbedFrame{f->gray, f->seq};
    } catch (const std::exception& e) {
      if (!util::StopRequested()) throw;
      *reason = std::string("interrupted: ") + e.what();
      return std::nullopt;
    }
  };
  const bool ansi = ::isatty(::fileno(stdout));
  std::printf("capture: hold the board still in each place; '#' covered, '.' still needed, 'o' under the board now; "
              "Ctrl-C stops and keeps the views so far\n");
  std::fflush(stdout);
  const CaptureResult r = CaptureViews(o, grab, stdout, ansi, [] { return !util::StopRequested(); });
  const bool interrupted = util::StopRequested() && !r.done;
  std::printf("%s%s%zu views in %s from %d frames%s\nnext: %s\n", interrupted ? "\ninterrupted: stopped by Ctrl-C\n" : "",
              ansi && !interrupted ? "" : r.coverage.c_str(), r.files.size(), o.out.c_str(), r.frames,
              r.done ? "" : " (stopped before --count or full coverage)", IntrinsicsCommand(o).c_str());
  std::fflush(stdout);
  if (r.files.size() < 3) {
    if (interrupted) {
      std::printf("note: intrinsics needs at least 3 views; run capture again into another folder\n");
      return 0;
    }
    throw util::ConfigError(o.out, "", "only " + std::to_string(r.files.size()) + " views kept (intrinsics needs at least 3)");
  }
  return 0;
}

}  // namespace birdseye::calib
