// birdseye-eval's command line: selfloc, lanes, static, robustness. Each writes its Markdown
// tables to stdout and, with --out, Markdown + CSV + PNG figures to a folder.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "core/field/field_layout.h"
#include "core/util/config_error.h"
#include "core/util/logging.h"
#include "core/util/number_lists.h"
#include "core/util/tool_main.h"
#include "core/messages/belief_files.h"
#include "core/report/figures.h"
#include "eval/eval_tool.h"
#include "eval/inputs.h"
#include "eval/lanes.h"
#include "eval/objects.h"
#include "eval/robustness.h"
#include "eval/selfloc.h"
#include "eval/static_eval.h"

namespace birdseye::eval {

namespace {

namespace fs = std::filesystem;

// Splits NAME=REST; throws naming the option.
std::pair<std::string, std::string> NameValue(const std::string& option, const std::string& s, const std::string& expected) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0) throw util::ConfigError(option, s, "expected " + expected);
  return {s.substr(0, eq), s.substr(eq + 1)};
}

// Writes a report file into out; reports where it went.
void WriteFile(const std::string& out, const std::string& name, const std::string& text) {
  const auto path = fs::path(out) / name;
  std::ofstream f(path);
  if (!(f << text)) throw util::ConfigError(path.string(), "", "cannot write the report");
}

void SaveFigure(bool ok, const std::string& why) {
  if (!ok) throw util::ConfigError("figure", "", why);
}

std::vector<cv::Point2d> Xy(const std::vector<Pose2>& v) {
  std::vector<cv::Point2d> out;
  for (const auto& p : v) out.push_back({p.x, p.y});
  return out;
}

// Truth and belief of one robot on the map.
bool TrajectoryFigure(const std::string& robot, const std::vector<Pose2>& truth, const std::vector<Pose2>& belief,
                      const std::string& path, std::string* why) {
  report::Figure f(900, 700, "Trajectory of " + robot + ": ground truth and belief", "x, m", "y, m");
  auto all = Xy(truth);
  const auto b = Xy(belief);
  all.insert(all.end(), b.begin(), b.end());
  f.FitRange(all, 0.08, true);
  f.Line(Xy(truth), report::kBlue, 2);
  f.Line(b, report::kOrange, 1);
  f.Legend({{"birdseye (truth)", report::kBlue}, {"belief", report::kOrange}});
  return f.Save(path, why);
}

int Selfloc(const std::vector<std::string>& pairs, const std::string& log, const std::vector<std::string>& only,
            const std::vector<std::string>& objects, const std::vector<std::string>& extra_truth, const SelflocOptions& so,
            const ObjectOptions& oo, const std::string& out) {
  std::map<std::string, std::vector<Pose2>> truth, belief;
  std::map<std::string, std::vector<ObjectBelief>> object_beliefs;
  if (!log.empty()) {
    auto rec = LoadRecording(log);
    std::fprintf(stderr, "%s: ground truth from %s (%zu robots), beliefs of %zu robots%s\n", log.c_str(), rec.truth_topic.c_str(),
                 rec.truth.size(), rec.belief.size(), rec.incomplete_segments ? ", a segment ended early (read up to the break)" : "");
    truth = std::move(rec.truth);
    belief = std::move(rec.belief);
    object_beliefs = std::move(rec.objects);
  }
  for (const auto& p : pairs) {
    const auto [name, files] = NameValue("--robot", p, "NAME=TRUTH.tum:BELIEF.(tum|csv)");
    const auto colon = files.rfind(':');
    if (colon == std::string::npos) throw util::ConfigError("--robot", p, "expected NAME=TRUTH.tum:BELIEF.(tum|csv)");
    truth[name] = LoadTrajectory(files.substr(0, colon));
    belief[name] = LoadTrajectory(files.substr(colon + 1));
  }
  for (const auto& p : extra_truth) {
    const auto [name, file] = NameValue("--truth", p, "NAME=TRUTH.tum");
    truth[name] = LoadTrajectory(file);
  }
  for (const auto& p : objects) {
    const auto [name, file] = NameValue("--objects", p, "NAME=OBJECTS.csv");
    // Beliefs from files: every belief pose is an instant the robot reported (possibly nothing).
    const auto obs = messages::LoadObservations(file);
    const auto merged = messages::BeliefsFromFiles(name, belief.count(name) ? belief[name] : std::vector<Pose2>{}, obs);
    auto& v = object_beliefs[name];
    v.clear();
    for (const auto& b : merged) v.push_back({b.t_ns * 1e-9, b.objects});
  }
  auto wanted = [&](const std::string& r) { return only.empty() || std::find(only.begin(), only.end(), r) != only.end(); };
  std::vector<SelflocResult> results;
  for (const auto& [name, b] : belief) {
    if (!wanted(name)) continue;
    const auto t = truth.find(name);
    if (t == truth.end()) {
      std::fprintf(stderr, "warning: %s: beliefs but no ground truth for this robot\n", name.c_str());
      continue;
    }
    results.push_back(EvaluateSelfloc(name, t->second, b, so));
    if (results.back().matched == 0) {
      std::fprintf(stderr, "warning: %s: no belief pose falls within the truth's time span (clock offset? --time-offset)\n",
                   name.c_str());
    }
  }
  std::vector<ObjectResult> object_results;
  for (const auto& [name, obs] : object_beliefs) {
    if (wanted(name)) object_results.push_back(EvaluateObjects(name, obs, truth, oo));
  }
  if (results.empty() && object_results.empty()) {
    throw util::ConfigError(log.empty() ? "--robot" : log, "", "no robot with both beliefs and ground truth to evaluate");
  }
  std::string md = SelflocMarkdown(results);
  if (!object_results.empty()) md += "\n" + ObjectsMarkdown(object_results, oo.radius_m);
  std::printf("%s", md.c_str());
  if (!out.empty()) {
    fs::create_directories(out);
    WriteFile(out, "selfloc.md", md);
    WriteFile(out, "selfloc.csv", SelflocCsv(results));
    if (!object_results.empty()) WriteFile(out, "objects.csv", ObjectsCsv(object_results));
    std::string why;
    std::vector<double> all_mm;
    for (const auto& r : results) {
      SaveFigure(TrajectoryFigure(r.robot, truth[r.robot], belief[r.robot], (fs::path(out) / ("selfloc_" + r.robot + ".png")).string(), &why), why);
      for (double e : r.position_errors_m) all_mm.push_back(1000 * e);
    }
    SaveFigure(report::SaveHistogram(all_mm, 40, "Belief position error, all robots", "error, mm", (fs::path(out) / "selfloc_errors.png").string(), &why), why);
    std::printf("wrote %s: selfloc.md, selfloc.csv, selfloc_errors.png and one trajectory figure per robot\n", out.c_str());
  }
  return 0;
}

int Lanes(const std::string& field_path, const std::vector<std::string>& robots, const std::string& lane_name,
          const std::string& reference, const PathOptions& po, const std::string& out) {
  const auto layout = field::LoadFieldLayout(field_path);
  if (layout.lanes.empty()) throw util::ConfigError(field_path, "lanes", "the field file has no lanes");
  std::vector<LaneResult> results;
  std::map<std::string, std::vector<Pose2>> trajectories;
  for (const auto& p : robots) {
    const auto [name, file] = NameValue("--robot", p, "NAME=TRAJECTORY.(tum|csv)");
    const auto& tr = trajectories[name] = LoadTrajectory(file);
    bool any = false;
    for (const auto& lane : layout.lanes) {
      if (!lane_name.empty() && lane.name != lane_name) continue;
      results.push_back(EvaluateLane(name, tr, lane));
      any = true;
    }
    if (!any) throw util::ConfigError(field_path, "lanes", "no lane named '" + lane_name + "'");
  }
  // A reference path: a trajectory file, or the lane named by --lane (its centre).
  std::vector<PathResult> paths;
  if (!reference.empty()) {
    std::vector<Eigen::Vector2d> ref;
    std::string ref_name = reference;
    if (reference.rfind("lane:", 0) == 0) {
      ref_name = reference.substr(5);
      const auto it = std::find_if(layout.lanes.begin(), layout.lanes.end(), [&](const field::Lane& l) { return l.name == ref_name; });
      if (it == layout.lanes.end()) throw util::ConfigError(field_path, "lanes", "no lane named '" + ref_name + "' for --reference");
      ref = it->centre;
    } else {
      for (const auto& p : LoadTrajectory(reference)) ref.push_back({p.x, p.y});
      if (ref.size() < 2) throw util::ConfigError(reference, "", "a reference path needs at least 2 poses");
    }
    for (const auto& [name, tr] : trajectories) paths.push_back(EvaluatePath(name, tr, ref_name, ref, po.turn_curvature));
  }
  std::string md = LanesMarkdown(results);
  if (!paths.empty()) md += "\n" + PathsMarkdown(paths);
  std::printf("%s", md.c_str());
  if (!out.empty()) {
    fs::create_directories(out);
    WriteFile(out, "lanes.md", md);
    WriteFile(out, "lanes.csv", LanesCsv(results));
    if (!paths.empty()) WriteFile(out, "paths.csv", PathsCsv(paths));
    report::Figure f(900, 700, "Lanes and trajectories", "x, m", "y, m");
    std::vector<cv::Point2d> extent = {{0, 0}, {layout.width, layout.length}};
    for (const auto& lane : layout.lanes) {
      for (const auto& q : lane.centre) extent.push_back({q.x(), q.y()});
    }
    for (const auto& [_, tr] : trajectories) {
      for (const auto& q : tr) extent.push_back({q.x, q.y});
    }
    f.FitRange(extent, 0.03, true);
    for (const auto& lane : layout.lanes) {
      std::vector<cv::Point2d> c;
      for (const auto& q : lane.centre) c.push_back({q.x(), q.y()});
      const double px_per_m = f.ToPixel({1, 0}).x - f.ToPixel({0, 0}).x;
      f.Line(c, cv::Scalar(220, 220, 220), std::max(1, static_cast<int>(lane.width * px_per_m)));
      f.Line(c, report::kGrey, 1);
      if (!c.empty()) f.Text(c.front(), lane.name, report::kGrey);
    }
    std::vector<std::pair<std::string, cv::Scalar>> legend;
    size_t k = 0;
    for (const auto& [name, tr] : trajectories) {
      f.Line(Xy(tr), report::SeriesColour(k), 2);
      legend.push_back({name, report::SeriesColour(k++)});
    }
    f.Legend(legend);
    std::string why;
    SaveFigure(f.Save((fs::path(out) / "lanes.png").string(), &why), why);
    std::printf("wrote %s: lanes.md, lanes.csv, lanes.png\n", out.c_str());
  }
  return 0;
}

FrameLog ReadInputs(const std::vector<std::string>& inputs) {
  FrameLog log;
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::fprintf(stderr, "reading %s (%zu/%zu)\n", inputs[i].c_str(), i + 1, inputs.size());
    AddFrames(inputs[i], &log);
  }
  if (log.malformed) std::fprintf(stderr, "warning: %zu frames did not decode and were skipped\n", log.malformed);
  return log;
}

int Static(const std::string& positions_path, const std::vector<std::string>& inputs, const StaticOptions& so, const std::string& out) {
  const auto positions = LoadPositions(positions_path);
  const auto log = ReadInputs(inputs);
  const auto r = EvaluateStatic(positions, log, so);
  const std::string md = StaticMarkdown(r);
  std::printf("%s", md.c_str());
  if (!out.empty()) {
    fs::create_directories(out);
    WriteFile(out, "static.md", md);
    WriteFile(out, "static.csv", StaticCsv(r));
    std::string why;
    SaveFigure(StaticFigure(r, (fs::path(out) / "static.png").string(), &why), why);
    std::printf("wrote %s: static.md, static.csv, static.png\n", out.c_str());
  }
  return r.missing == positions.size() ? 1 : 0;
}

int Robustness(const std::map<Experiment, std::pair<std::vector<std::string>, std::string>>& experiments,
               const RobustnessOptions& ro, const std::string& out) {
  std::vector<ExperimentResult> results;
  for (const auto& [e, spec] : experiments) {
    if (spec.first.empty()) continue;
    if (spec.second.empty()) throw util::ConfigError("--" + ToString(e) + "-tags", "", "give the tag ids of the " + ToString(e) + " markers");
    results.push_back(EvaluateRobustness(e, util::ParseIntList("--" + ToString(e) + "-tags", spec.second), ReadInputs(spec.first), ro));
  }
  if (results.empty()) throw util::ConfigError("birdseye-eval robustness", "", "give at least one of --static, --removed, --dynamic");
  const std::string md = RobustnessMarkdown(results);
  std::printf("%s", md.c_str());
  if (!out.empty()) {
    fs::create_directories(out);
    WriteFile(out, "robustness.md", md);
    WriteFile(out, "robustness.csv", RobustnessCsv(results));
    std::string why;
    SaveFigure(RobustnessFigure(results, (fs::path(out) / "robustness.png").string(), &why), why);
    std::printf("wrote %s: robustness.md, robustness.csv, robustness.png\n", out.c_str());
  }
  return 0;
}

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app{"birdseye-eval: robots measured against birdseye's ground truth"};
  app.require_subcommand(1);
  app.fallthrough();  // --log-level also after the subcommand
  std::string out, log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")->capture_default_str();

  std::vector<std::string> pairs, only, objects, extra_truth;
  std::string log;
  SelflocOptions so;
  ObjectOptions oo;
  auto* selfloc = app.add_subcommand("selfloc", "self-localisation: belief vs ground truth per robot (RMSE, std, APE, RPE), "
                                                "hallucinations and oversights of observed objects");
  selfloc->add_option("--log", log, "aggregator recording (file or folder): truth from birdseye/track, beliefs from birdseye/belief");
  selfloc->add_option("--robot", pairs, "NAME=TRUTH.tum:BELIEF.(tum|csv) from files, repeat per robot");
  selfloc->add_option("--only", only, "evaluate only these robots");
  selfloc->add_option("--objects", objects, "NAME=OBJECTS.csv (t,label,x,y): objects the robot believed it saw");
  selfloc->add_option("--truth", extra_truth, "NAME=TRUTH.tum: ground truth of a robot with no belief (an object to be seen)");
  selfloc->add_option("--max-gap", so.max_gap_s, "longest truth gap to interpolate across, s")->capture_default_str();
  selfloc->add_option("--time-offset", so.time_offset_s, "added to belief times, s")->capture_default_str();
  selfloc->add_option("--radius", oo.radius_m, "object match radius, m")->capture_default_str();
  selfloc->add_option("--view-radius", oo.view_radius_m, "objects farther from the robot are not expected to be seen (0: all), m")
      ->capture_default_str();
  selfloc->add_option("--out", out, "folder for selfloc.md, selfloc.csv, objects.csv and figures");

  std::vector<std::string> lane_robots;
  std::string field_path, lane_name;
  auto* lanes = app.add_subcommand("lanes", "per robot and lane: time inside, lateral offset, average speed, path length");
  lanes->add_option("--field", field_path, "field layout with lanes")->required();
  lanes->add_option("--robot", lane_robots, "NAME=TRAJECTORY.(tum|csv), repeat per robot")->required();
  lanes->add_option("--lane", lane_name, "only this lane (default: every lane)");
  std::string reference;
  PathOptions po;
  lanes->add_option("--reference", reference, "reference path: a trajectory file (TUM or CSV) or lane:NAME; reports the "
                                              "deviation from it overall and in turns");
  lanes->add_option("--turn-curvature", po.turn_curvature, "reference path turns faster than this are turns, rad/m")->capture_default_str();
  lanes->add_option("--out", out, "folder for lanes.md, lanes.csv, paths.csv and lanes.png");

  std::string positions;
  std::vector<std::string> static_inputs;
  StaticOptions sto;
  auto* stat = app.add_subcommand("static", "surveyed positions x N samples: per-axis mean +- std, centralised vs dispersed, per zone");
  stat->add_option("--positions", positions, "CSV name,tag,x,y[,group[,t_from,t_to]]")->required();
  stat->add_option("--input", static_inputs, "recording (file or folder) or [ZONE=]node.jsonl, repeatable")->required();
  stat->add_option("--samples", sto.samples, "samples per position (0: all)")->capture_default_str();
  stat->add_option("--out", out, "folder for static.md, static.csv and static.png");

  std::map<Experiment, std::pair<std::vector<std::string>, std::string>> experiments;
  RobustnessOptions ro;
  auto* robust = app.add_subcommand("robustness", "marker detection rates: static, removed, dynamic (Table 1 of the AGILO paper)");
  for (auto e : {Experiment::kStatic, Experiment::kRemoved, Experiment::kDynamic}) {
    const std::string n = ToString(e);
    robust->add_option("--" + n, experiments[e].first, "input of the " + n + " experiment: recording or [ZONE=]node.jsonl, repeatable");
    robust->add_option("--" + n + "-tags", experiments[e].second, "tag ids of the " + n + " markers, comma-separated");
  }
  robust->add_option("--visit-gap", ro.visit_gap_s, "dynamic: a longer gap between detections ends a visit, s")->capture_default_str();
  robust->add_option("--out", out, "folder for robustness.md, robustness.csv and robustness.png");

  return util::RunTool(app, argc, argv, "birdseye-eval", log_level, [&] {
    std::string why;
    auto check = [&](const auto& options) {
      if (!options.Check(&why)) throw std::invalid_argument(why);
    };
    if (*selfloc) {
      oo.max_gap_s = so.max_gap_s;
      check(so);
      check(oo);
      BE_LOG_INFO("birdseye-eval: selfloc log={} robots={} truth={} objects={} only={} max_gap_s={} time_offset_s={} radius_m={} "
                  "view_radius_m={} out={}", log.empty() ? "-" : log, pairs.size(), extra_truth.size(), objects.size(), only.size(),
                  so.max_gap_s, so.time_offset_s, oo.radius_m, oo.view_radius_m, out.empty() ? "-" : out);
      if (log.empty() && pairs.empty()) throw util::ConfigError("birdseye-eval selfloc", "", "give --log or --robot");
      return Selfloc(pairs, log, only, objects, extra_truth, so, oo, out);
    }
    if (*lanes) {
      check(po);
      BE_LOG_INFO("birdseye-eval: lanes field={} robots={} lane={} reference={} turn_curvature={} out={}", field_path, lane_robots.size(),
                  lane_name.empty() ? "(every)" : lane_name, reference.empty() ? "-" : reference, po.turn_curvature,
                  out.empty() ? "-" : out);
      return Lanes(field_path, lane_robots, lane_name, reference, po, out);
    }
    if (*stat) {
      check(sto);
      BE_LOG_INFO("birdseye-eval: static positions={} inputs={} samples={} out={}", positions, static_inputs.size(), sto.samples,
                  out.empty() ? "-" : out);
      return Static(positions, static_inputs, sto, out);
    }
    if (*robust) {
      check(ro);
      BE_LOG_INFO("birdseye-eval: robustness static={} removed={} dynamic={} visit_gap_s={} out={}",
                  experiments[Experiment::kStatic].first.size(), experiments[Experiment::kRemoved].first.size(),
                  experiments[Experiment::kDynamic].first.size(), ro.visit_gap_s, out.empty() ? "-" : out);
      return Robustness(experiments, ro, out);
    }
    return 0;
  });
}

}  // namespace birdseye::eval
