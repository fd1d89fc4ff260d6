#include "viewer/app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#define GL_SILENCE_DEPRECATION
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <zmq.hpp>

#include "core/record/log_reader.h"
#include "core/util/config_error.h"
#include "core/wire/wire.h"
#include "viewer/draw.h"
#include "viewer/model.h"

namespace birdseye::viewer {

bool ViewerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (field_path.empty()) return fail("--field is required");
  if (width < 200 || height < 150) return fail("--width/--height at least 200x150");
  if (!(speed > 0)) return fail("--speed must be positive");
  if (frames < 1) return fail("--frames must be at least 1");
  return true;
}

namespace {

struct Recording {
  std::vector<messages::WorldState> states;  // time order
  std::vector<messages::Event> events;
  std::vector<messages::Belief> beliefs;     // time order
};

Recording LoadRecording(const std::string& path, std::string* why) {
  Recording r;
  std::string err;
  for (const auto& m : record::ReadTopics(record::Segments(path), {wire::kTopicWorld, wire::kTopicEvent, wire::kTopicBelief})) {
    if (m.topic == wire::kTopicWorld) {
      if (auto w = wire::DecodeWorldState(m.data, &err)) r.states.push_back(*w);
    } else if (m.topic == wire::kTopicEvent) {
      if (auto e = wire::DecodeEvent(m.data, &err)) r.events.push_back(*e);
    } else if (auto b = wire::DecodeBelief(m.data, &err)) {
      r.beliefs.push_back(*b);
    }
  }
  std::stable_sort(r.states.begin(), r.states.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  std::stable_sort(r.beliefs.begin(), r.beliefs.end(), [](const auto& a, const auto& b) { return a.Time() < b.Time(); });
  if (r.states.empty() && why) *why = path + ": no birdseye/world messages in the recording";
  return r;
}

// The model as it is at replay time t: the trail window's states fed in order, so the same t
// always gives the same picture.
void SeekTo(const Recording& rec, int64_t t_ns, double trail_s, Model* model) {
  model->Reset();
  const int64_t from = t_ns - static_cast<int64_t>(trail_s * 1e9);
  auto it = std::lower_bound(rec.states.begin(), rec.states.end(), from, [](const auto& s, int64_t t) { return s.t_ns < t; });
  for (; it != rec.states.end() && it->t_ns <= t_ns; ++it) model->Feed(*it);
  for (const auto& e : rec.events) {
    if (e.t_ns <= t_ns && e.t_ns > from) model->AddEvent(e);
  }
  for (const auto& b : rec.beliefs) {
    if (b.Time() > t_ns) break;
    if (b.Time() > from) model->AddBelief(b);
  }
}

bool SavePng(const std::string& path, int w, int h) {
  cv::Mat rgba(h, w, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat flipped, bgr;
  cv::flip(rgba, flipped, 0);
  cv::cvtColor(flipped, bgr, cv::COLOR_RGBA2BGR);
  return cv::imwrite(path, bgr);
}

}  // namespace

int RunViewer(const ViewerOptions& o) {
  std::string why;
  if (!o.Check(&why)) {
    std::fprintf(stderr, "birdseye-viewer: error: %s\n", why.c_str());
    return 2;
  }
  std::unique_ptr<Model> model;
  Recording rec;
  try {
    model = std::make_unique<Model>(field::LoadFieldLayout(o.field_path), o.trail_seconds);
    for (const auto& z : o.zone_paths) model->AddZone(vision::LoadZone(z));
  } catch (const util::ConfigError& e) {
    std::fprintf(stderr, "birdseye-viewer: error: %s\n", e.what());
    return 2;
  }
  if (o.synthetic_robots > 0) {
    // A made-up site: robots r1..rN on circles over a polygon split into a grid of zones.
    field::FieldLayout f = model->layout();
    f.robots.clear();
    for (int i = 0; i < o.synthetic_robots; ++i) {
      f.robots.push_back({"r" + std::to_string(i + 1), 100 + i, 0.1, 0.1, 0, 0.08});
    }
    if (f.width <= 0) f.width = 6;
    if (f.length <= 0) f.length = 4;
    model = std::make_unique<Model>(f, o.trail_seconds);
    const int zx = std::max(1, (o.synthetic_zones + 1) / 2), zy = o.synthetic_zones > 1 ? 2 : 1;
    for (int j = 0; j < zy; ++j) {
      for (int i = 0; i < zx; ++i) {
        vision::Zone z;
        z.name = "zone" + std::to_string(j * zx + i + 1);
        z.camera.width = 960;
        z.camera.height = 540;
        z.camera.fx = z.camera.fy = 960 * 2.0 / (f.width / zx + 0.4);
        z.camera.cx = 479.5;
        z.camera.cy = 269.5;
        Eigen::Matrix3d nadir;
        nadir << 1, 0, 0, 0, -1, 0, 0, 0, -1;
        z.polygon_from_camera.linear() = nadir;
        z.polygon_from_camera.translation() = Eigen::Vector3d((i + 0.5) * f.width / zx, (j + 0.5) * f.length / zy, 2.0);
        model->AddZone(z);
      }
    }
  }
  if (!o.replay.empty()) {
    rec = LoadRecording(o.replay, &why);
    if (rec.states.empty()) {
      std::fprintf(stderr, "birdseye-viewer: error: %s\n", why.c_str());
      return 2;
    }
  }
  if (!glfwInit()) {
    std::fprintf(stderr, "birdseye-viewer: error: cannot open a display (set DISPLAY, or run under xvfb-run)\n");
    return 2;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
  GLFWmonitor* monitor = o.dashboard && o.screenshot.empty() ? glfwGetPrimaryMonitor() : nullptr;
  int width = o.width, height = o.height;
  if (monitor) {
    const GLFWvidmode* mode = glfwGetVideoMode(monitor);
    width = mode->width;
    height = mode->height;
  }
  GLFWwindow* window = glfwCreateWindow(width, height, o.dashboard ? "birdseye dashboard" : "birdseye", monitor, nullptr);
  if (!window) {
    std::fprintf(stderr, "birdseye-viewer: error: cannot create an OpenGL 3.0 window\n");
    glfwTerminate();
    return 2;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(o.screenshot.empty() ? 1 : 0);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the same layout every run (and for screenshots)
  ImGui::StyleColorsDark();
  if (o.dashboard) io.FontGlobalScale = 1.6f;
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 130");

  DrawOptions draw;
  GLuint background = 0;
  if (!model->layout().background.image.empty()) {
    cv::Mat img = cv::imread(model->layout().background.image, cv::IMREAD_COLOR);
    if (img.empty()) {
      std::fprintf(stderr, "birdseye-viewer: warning: %s: field background image not readable; drawing without it\n",
                   model->layout().background.image.c_str());
    } else {
      cv::Mat rgba;
      cv::cvtColor(img, rgba, cv::COLOR_BGR2RGBA);
      glGenTextures(1, &background);
      glBindTexture(GL_TEXTURE_2D, background);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, rgba.cols, rgba.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
      draw.background = reinterpret_cast<ImTextureID>(static_cast<intptr_t>(background));
      draw.background_aspect = static_cast<double>(img.rows) / img.cols;
    }
  }
  zmq::context_t ctx;
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  if (o.replay.empty()) {
    sub.set(zmq::sockopt::linger, 0);
    sub.set(zmq::sockopt::subscribe, wire::kTopicWorld);
    sub.set(zmq::sockopt::subscribe, wire::kTopicEvent);
    sub.set(zmq::sockopt::subscribe, wire::kTopicStatus);
    sub.set(zmq::sockopt::subscribe, wire::kTopicBelief);
    if (o.node.empty()) {
      sub.connect(o.subscribe);
    } else {
      sub.set(zmq::sockopt::subscribe, wire::kTopicFrame);
      sub.connect(o.node);
    }
  }
  draw.dashboard = o.dashboard;
  draw.highlight = o.highlight;
  std::string follow = o.follow;
  bool playing = !o.paused;
  double speed = o.speed;
  const int64_t rec_start = rec.states.empty() ? 0 : rec.states.front().t_ns;
  const int64_t rec_end = rec.states.empty() ? 0 : rec.states.back().t_ns;
  double replay_s = o.replay_start_s;
  if (!o.replay.empty()) SeekTo(rec, rec_start + static_cast<int64_t>(replay_s * 1e9), o.trail_seconds, model.get());
  bool view_fitted = false;
  MapView view;
  std::vector<Eigen::Vector2d> measure;  // up to two clicked points, m
  int frame = 0;
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  int bench_frames = 0;
  int status = 0;
  while (!glfwWindowShouldClose(window)) {
    glfwPollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (o.synthetic_robots > 0) {
      const double t = std::chrono::duration<double>(now - start).count();
      messages::WorldState w;
      w.t_ns = static_cast<int64_t>(t * 1e9);
      const auto& layout = model->layout();
      for (int i = 0; i < o.synthetic_robots; ++i) {
        messages::Track tr;
        tr.robot = layout.robots[i].name;
        tr.tag = layout.robots[i].tag;
        const double cx = layout.width * (0.15 + 0.7 * ((i * 37) % 100) / 100.0), cy = layout.length * (0.15 + 0.7 * ((i * 61) % 100) / 100.0);
        const double r = 0.2 + 0.3 * ((i * 13) % 10) / 10.0, a0 = 0.5 * t + i;
        tr.x = cx + r * std::cos(a0);
        tr.y = cy + r * std::sin(a0);
        tr.yaw = a0 + M_PI / 2;
        tr.vx = -0.5 * r * std::sin(a0);
        tr.vy = 0.5 * r * std::cos(a0);
        tr.cov_xy = Eigen::Matrix2d::Identity() * 1e-6;
        tr.state = messages::TrackState::kConfirmed;
        w.tracks.push_back(tr);
      }
      for (int z = 0; z < o.synthetic_zones; ++z) w.zones.push_back({"zone" + std::to_string(z + 1), z == 1, 30, w.t_ns, 0, "", 0});
      model->Feed(w);
    } else if (o.replay.empty()) {
      for (int k = 0; k < 200; ++k) {
        zmq::message_t topic, body;
        if (!sub.recv(topic, zmq::recv_flags::dontwait)) break;
        if (!topic.more() || !sub.recv(body, zmq::recv_flags::dontwait)) continue;
        std::string err;
        const std::string t = topic.to_string();
        if (t == wire::kTopicWorld) {
          if (auto w = wire::DecodeWorldState(body.to_string(), &err)) model->Feed(*w);
        } else if (t == wire::kTopicFrame) {
          // Straight from one node: each detection is shown as it is, no fusion.
          if (auto f = wire::DecodeZoneFrame(body.to_string(), &err)) {
            messages::WorldState w;
            w.t_ns = f->t_capture_ns;
            for (const auto& d : f->detections) {
              messages::Track tr;
              tr.robot = d.robot;
              tr.tag = d.tag;
              tr.x = d.x;
              tr.y = d.y;
              tr.yaw = d.yaw;
              tr.cov_xy = d.cov_xy;
              tr.yaw_var = d.yaw_var;
              tr.state = messages::TrackState::kConfirmed;
              tr.last_seen_ns = f->t_capture_ns;
              tr.zones = {f->node_id};
              w.tracks.push_back(tr);
            }
            w.zones.push_back({f->node_id, false, 0, f->t_capture_ns, 0, "", f->seq + 1, 0, 0});
            model->Feed(w);
          }
        } else if (t == wire::kTopicStatus) {
          if (auto s = wire::DecodeNodeStatus(body.to_string(), &err)) model->AddStatus(*s);
        } else if (t == wire::kTopicBelief) {
          if (auto b = wire::DecodeBelief(body.to_string(), &err)) model->AddBelief(*b);
        } else if (auto e = wire::DecodeEvent(body.to_string(), &err)) {
          model->AddEvent(*e);
        }
      }
    } else if (playing && o.screenshot.empty()) {
      replay_s = std::min(replay_s + dt * speed, (rec_end - rec_start) * 1e-9);
      SeekTo(rec, rec_start + static_cast<int64_t>(replay_s * 1e9), o.trail_seconds, model.get());
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    int fb_w, fb_h;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    const float side = (o.panels && !o.dashboard) ? 540.f : 0.f;
    const ImVec2 map_min(0, 0), map_max(static_cast<float>(fb_w) - side, static_cast<float>(fb_h) - (o.replay.empty() ? 0.f : 60.f));
    if (!view_fitted) {
      view = MapView::Fit(model->layout().width, model->layout().length, map_min.x, map_min.y, map_max.x - map_min.x, map_max.y - map_min.y);
      view_fitted = true;
    }
    // Interaction on the map: wheel zoom, drag pan, click twice to measure, hover for details.
    if (!io.WantCaptureMouse) {
      if (io.MouseWheel != 0) view.ZoomAt(io.MousePos.x, io.MousePos.y, std::pow(1.15, io.MouseWheel));
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) view.Pan(io.MouseDelta.x, io.MouseDelta.y);
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
        if (measure.size() == 2) measure.clear();
        measure.push_back(view.PolygonFromScreen(io.MousePos.x, io.MousePos.y));
      }
    }
    if (!follow.empty()) {
      for (const auto& t : model->state().tracks) {
        if (t.robot == follow) view.CentreOn(t.x, t.y, (map_min.x + map_max.x) / 2, (map_min.y + map_max.y) / 2);
      }
    }
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    DrawMap(dl, *model, view, draw, map_min, map_max);
    if (!measure.empty()) {
      const auto a = view.ScreenFromPolygon(measure[0].x(), measure[0].y());
      dl->AddCircleFilled(ImVec2(a.x(), a.y()), 4, IM_COL32(255, 255, 0, 255));
      if (measure.size() == 2) {
        const auto b = view.ScreenFromPolygon(measure[1].x(), measure[1].y());
        dl->AddLine(ImVec2(a.x(), a.y()), ImVec2(b.x(), b.y()), IM_COL32(255, 255, 0, 255), 2);
        char t[48];
        std::snprintf(t, sizeof(t), "%.3f m", (measure[1] - measure[0]).norm());
        dl->AddText(ImVec2((a.x() + b.x()) / 2, (a.y() + b.y()) / 2), IM_COL32(255, 255, 0, 255), t);
      }
    }
    for (const auto& t : model->state().tracks) {
      const auto s = view.ScreenFromPolygon(t.x, t.y);
      if (std::hypot(io.MousePos.x - s.x(), io.MousePos.y - s.y()) < 12 && !io.WantCaptureMouse) {
        ImGui::BeginTooltip();
        ImGui::Text("%s (tag %d)\nx %.3f m  y %.3f m  yaw %.1f deg\nspeed %.2f m/s  state %s\nsigma %.1f mm", t.robot.c_str(), t.tag,
                    t.x, t.y, t.yaw * 180 / M_PI, std::hypot(t.vx, t.vy), messages::ToString(t.state).c_str(),
                    1000 * std::sqrt(std::max(0.0, t.cov_xy.trace() / 2)));
        ImGui::EndTooltip();
      }
    }
    if (o.panels && !o.dashboard) {
      DrawPanels(*model, draw, &follow, o.replay.empty() && o.node.empty(),
                 !o.replay.empty() ? o.replay : !o.node.empty() ? o.node + " (one node)" : o.subscribe, map_max.x + 5, side - 10,
                 static_cast<float>(fb_h));
    }
    if (!o.replay.empty()) {
      ImGui::SetNextWindowPos(ImVec2(0, map_max.y), ImGuiCond_Always);
      ImGui::SetNextWindowSize(ImVec2(map_max.x, 60), ImGuiCond_Always);
      ImGui::Begin("Timeline", nullptr, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize);
      if (ImGui::Button(playing ? "pause" : "play")) playing = !playing;
      ImGui::SameLine();
      if (ImGui::Button("step")) {
        playing = false;
        replay_s += 1.0 / 30;
        SeekTo(rec, rec_start + static_cast<int64_t>(replay_s * 1e9), o.trail_seconds, model.get());
      }
      ImGui::SameLine();
      float sp = static_cast<float>(speed);
      ImGui::SetNextItemWidth(80);
      if (ImGui::SliderFloat("speed", &sp, 0.1f, 8.f, "%.1fx")) speed = sp;
      ImGui::SameLine();
      float pos = static_cast<float>(replay_s);
      ImGui::SetNextItemWidth(-1);
      if (ImGui::SliderFloat("##t", &pos, 0.f, static_cast<float>((rec_end - rec_start) * 1e-9), "%.2f s")) {
        replay_s = pos;
        SeekTo(rec, rec_start + static_cast<int64_t>(replay_s * 1e9), o.trail_seconds, model.get());
      }
      ImGui::End();
    }
    ImGui::Render();
    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.1f, 0.1f, 0.12f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!o.screenshot.empty() && ++frame >= o.frames) {
      if (!SavePng(o.screenshot, fb_w, fb_h)) {
        std::fprintf(stderr, "birdseye-viewer: error: %s: cannot write the screenshot\n", o.screenshot.c_str());
        status = 2;
      } else {
        // The transform the map was drawn with, for tests and documentation.
        std::printf("{\"screenshot\": \"%s\", \"px_per_m\": %.9f, \"origin_u\": %.6f, \"origin_v\": %.6f}\n", o.screenshot.c_str(),
                    view.px_per_m, view.origin_u, view.origin_v);
      }
      break;
    }
    glfwSwapBuffers(window);
    if (o.bench_seconds <= 0) {
      // At most 30 frames a second: the map needs no more, and the CPU is the nodes'.
      const auto due = now + std::chrono::milliseconds(33);
      std::this_thread::sleep_until(due);
    }
    if (o.bench_seconds > 0) {
      // Frames are counted once the trails are full (after trail_seconds), over bench_seconds.
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (elapsed >= o.trail_seconds) ++bench_frames;
      if (elapsed >= o.trail_seconds + o.bench_seconds) {
        std::printf("viewer: %d frames in %.2f s = %.1f fps with full trails (%d robots, %.0f s trails, %zu zones, %dx%d)\n",
                    bench_frames, o.bench_seconds, bench_frames / o.bench_seconds, static_cast<int>(model->state().tracks.size()),
                    o.trail_seconds, model->footprints().size(), fb_w, fb_h);
        break;
      }
    }
  }
  if (background) glDeleteTextures(1, &background);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace birdseye::viewer
