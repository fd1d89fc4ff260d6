#include "viewer/app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#define GL_SILENCE_DEPRECATION
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/util/config_error.h"
#include "core/util/image_header.h"
#include "core/util/journal.h"
#include "core/util/logging.h"
#include "viewer/camera_panel.h"
#include "viewer/draw.h"
#include "viewer/feed.h"
#include "viewer/replay_feed.h"

namespace birdseye::viewer {

namespace {

using Clock = std::chrono::steady_clock;

constexpr float kPanelsWidthPx = 540;   // the panels' column at the right
constexpr float kTimelineHeightPx = 60;  // the replay's timeline under the map

bool SavePng(const std::string& path, int w, int h) {
  cv::Mat rgba(h, w, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat flipped, bgr;
  cv::flip(rgba, flipped, 0);
  cv::cvtColor(flipped, bgr, cv::COLOR_RGBA2BGR);
  return cv::imwrite(path, bgr);
}

// The GLFW window with its OpenGL 3 context and Dear ImGui on it, and the field's background
// texture; all released on destruction.
class Window {
 public:
  // Opens the window the options ask for (fullscreen for a dashboard on screen); nullptr with
  // *why when there is no display or no OpenGL 3.0.
  static std::unique_ptr<Window> Open(const ViewerOptions& o, std::string* why) {
    if (!glfwInit()) {
      *why = "cannot open a display (set DISPLAY, or run under xvfb-run)";
      return nullptr;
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
      *why = "cannot create an OpenGL 3.0 window";
      glfwTerminate();
      return nullptr;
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
    return std::unique_ptr<Window>(new Window(window));
  }
  ~Window() {
    if (background_) glDeleteTextures(1, &background_);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* get() const { return window_; }
  // Uploads the field's background image (if it names one) and points *draw at it; a warning
  // and no background when it cannot be read.
  void LoadBackground(const field::FieldLayout& layout, DrawOptions* draw) {
    if (layout.background.image.empty()) return;
    std::string why;
    if (!util::CheckImageFile(layout.background.image, util::kMaxImagePixels, &why)) {  // the size from the header first
      BE_LOG_WARN("birdseye-viewer: {}: field background image not readable ({}); drawing without it", layout.background.image, why);
      return;
    }
    const cv::Mat img = cv::imread(layout.background.image, cv::IMREAD_COLOR);
    if (img.empty()) {
      BE_LOG_WARN("birdseye-viewer: {}: field background image not readable; drawing without it", layout.background.image);
      return;
    }
    cv::Mat rgba;
    cv::cvtColor(img, rgba, cv::COLOR_BGR2RGBA);
    glGenTextures(1, &background_);
    glBindTexture(GL_TEXTURE_2D, background_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, rgba.cols, rgba.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    draw->background = reinterpret_cast<ImTextureID>(static_cast<intptr_t>(background_));
    draw->background_aspect = static_cast<double>(img.rows) / img.cols;
  }

 private:
  explicit Window(GLFWwindow* window) : window_(window) {}
  GLFWwindow* window_;
  GLuint background_ = 0;
};

// Interaction on the map: wheel zoom, drag pan, right-click twice to measure (up to two points,
// m).
void HandleMapInput(const ImGuiIO& io, MapView* view, std::vector<Eigen::Vector2d>* measure) {
  if (io.WantCaptureMouse) return;
  if (io.MouseWheel != 0) view->ZoomAt(io.MousePos.x, io.MousePos.y, std::pow(1.15, io.MouseWheel));
  if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) view->Pan(io.MouseDelta.x, io.MouseDelta.y);
  if (ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
    if (measure->size() == 2) measure->clear();
    measure->push_back(view->PolygonFromScreen(io.MousePos.x, io.MousePos.y));
  }
}

// The measured points and, with two, the line between them labelled with its length.
void DrawMeasurement(ImDrawList* dl, const MapView& view, const std::vector<Eigen::Vector2d>& measure) {
  if (measure.empty()) return;
  const auto a = view.ScreenFromPolygon(measure[0].x(), measure[0].y());
  dl->AddCircleFilled(ImVec2(a.x(), a.y()), 4, IM_COL32(255, 255, 0, 255));
  if (measure.size() < 2) return;
  const auto b = view.ScreenFromPolygon(measure[1].x(), measure[1].y());
  dl->AddLine(ImVec2(a.x(), a.y()), ImVec2(b.x(), b.y()), IM_COL32(255, 255, 0, 255), 2);
  char t[48];
  std::snprintf(t, sizeof(t), "%.3f m", (measure[1] - measure[0]).norm());
  dl->AddText(ImVec2((a.x() + b.x()) / 2, (a.y() + b.y()) / 2), IM_COL32(255, 255, 0, 255), t);
}

// Details of the robot under the mouse, if any.
void DrawTrackTooltip(const ImGuiIO& io, const Model& model, const MapView& view) {
  if (io.WantCaptureMouse) return;
  for (const auto& t : model.state().tracks) {
    const auto s = view.ScreenFromPolygon(t.x, t.y);
    if (std::hypot(io.MousePos.x - s.x(), io.MousePos.y - s.y()) >= 12) continue;
    ImGui::BeginTooltip();
    ImGui::Text("%s (tag %d)\nx %.3f m  y %.3f m  yaw %.1f deg\nspeed %.2f m/s  state %s\nsigma %.1f mm", t.robot.c_str(), t.tag, t.x,
                t.y, t.yaw * 180 / M_PI, std::hypot(t.vx, t.vy), messages::ToString(t.state).c_str(),
                1000 * std::sqrt(std::max(0.0, t.cov_xy.trace() / 2)));
    ImGui::EndTooltip();
  }
}

// The replay's controls under the map: play/pause, step, speed, position.
void DrawTimeline(ReplayFeed* replay, float top, float width) {
  ImGui::SetNextWindowPos(ImVec2(0, top), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, kTimelineHeightPx), ImGuiCond_Always);
  ImGui::Begin("Timeline", nullptr, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize);
  if (ImGui::Button(replay->playing() ? "pause" : "play")) replay->set_playing(!replay->playing());
  ImGui::SameLine();
  if (ImGui::Button("step")) replay->Step();
  ImGui::SameLine();
  float speed = static_cast<float>(replay->speed());
  ImGui::SetNextItemWidth(80);
  if (ImGui::SliderFloat("speed", &speed, 0.1f, 8.f, "%.1fx")) replay->set_speed(speed);
  ImGui::SameLine();
  float pos = static_cast<float>(replay->position_s());
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderFloat("##t", &pos, 0.f, static_cast<float>(replay->length_s()), "%.2f s")) replay->Seek(pos);
  ImGui::End();
}

// The frame-rate benchmark: frames are counted once the trails are full (after trail_s), over
// bench_s.
struct Bench {
  double trail_s, bench_s;
  Clock::time_point start;
  int frames = 0;
  // Counts the frame that ended now; true when the benchmark is over.
  bool Count(Clock::time_point now) {
    const double elapsed = std::chrono::duration<double>(now - start).count();
    if (elapsed >= trail_s) ++frames;
    return elapsed >= trail_s + bench_s;
  }
};

}  // namespace

int RunViewer(const ViewerOptions& o) {
  std::string why;
  if (!o.Check(&why)) {
    util::PrintError("birdseye-viewer", why);
    return 2;
  }
  BE_LOG_INFO("birdseye-viewer: {}", ToString(o));
  zmq::context_t context;  // before the feed: its sockets close before the context ends
  std::unique_ptr<Model> model;
  std::unique_ptr<Feed> feed;
  try {
    model = MakeModel(o);
    feed = MakeFeed(o, &context);
  } catch (const util::ConfigError& e) {
    util::PrintError("birdseye-viewer", e.what());
    return 2;
  }
  std::unique_ptr<Window> window = Window::Open(o, &why);
  if (!window) {
    util::PrintError("birdseye-viewer", why);
    return 2;
  }
  DrawOptions draw;
  draw.dashboard = o.dashboard;
  draw.highlight = o.highlight;
  window->LoadBackground(model->layout(), &draw);
  CameraPanelModel cameras(o.cameras, model->layout(), RemoteCameraLinks());

  ImGuiIO& io = ImGui::GetIO();
  const bool panels = o.panels && !o.dashboard;
  std::string follow = o.follow;
  bool view_fitted = false;
  MapView view;
  std::vector<Eigen::Vector2d> measure;  // up to two clicked points, m
  int frame = 0;
  auto last = Clock::now();
  Bench bench{o.trail_seconds, o.bench_seconds, last};
  int status = 0;
  while (!glfwWindowShouldClose(window->get())) {
    glfwPollEvents();
    const auto now = Clock::now();
    feed->Advance(std::chrono::duration<double>(now - last).count(), model.get());
    last = now;
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    int fb_w, fb_h;
    glfwGetFramebufferSize(window->get(), &fb_w, &fb_h);
    ReplayFeed* replay = feed->replay();
    const float side = panels ? kPanelsWidthPx : 0.f;
    const ImVec2 map_min(0, 0), map_max(static_cast<float>(fb_w) - side, static_cast<float>(fb_h) - (replay ? kTimelineHeightPx : 0.f));
    if (!view_fitted) {
      view = MapView::Fit(model->layout().width, model->layout().length, map_min.x, map_min.y, map_max.x - map_min.x, map_max.y - map_min.y);
      view_fitted = true;
    }
    HandleMapInput(io, &view, &measure);
    if (!follow.empty()) {
      for (const auto& t : model->state().tracks) {
        if (t.robot == follow) view.CentreOn(t.x, t.y, (map_min.x + map_max.x) / 2, (map_min.y + map_max.y) / 2);
      }
    }
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    DrawMap(dl, *model, view, draw, map_min, map_max);
    DrawMeasurement(dl, view, measure);
    DrawTrackTooltip(io, *model, view);
    if (panels) DrawPanels(*model, draw, &follow, feed->recorded(), feed->Describe(), map_max.x + 5, side - 10, static_cast<float>(fb_h));
    if (replay) DrawTimeline(replay, map_max.y, map_max.x);
    cameras.AddDiscovered(model->statuses());
    const bool new_camera_frame = cameras.Poll();
    if (panels && cameras.active()) DrawCameraPanel(&cameras, new_camera_frame, 10, 10, std::min(640.f, map_max.x - 20));
    ImGui::Render();
    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.1f, 0.1f, 0.12f, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!o.screenshot.empty() && ++frame >= o.frames) {
      if (!SavePng(o.screenshot, fb_w, fb_h)) {
        util::PrintError("birdseye-viewer", o.screenshot + ": cannot write the screenshot");
        status = 2;
      } else {
        // The transform the map was drawn with, for tests and documentation.
        std::printf("{\"screenshot\": \"%s\", \"px_per_m\": %.9f, \"origin_u\": %.6f, \"origin_v\": %.6f}\n", o.screenshot.c_str(),
                    view.px_per_m, view.origin_u, view.origin_v);
      }
      break;
    }
    glfwSwapBuffers(window->get());
    if (o.bench_seconds > 0) {
      if (bench.Count(Clock::now())) {
        std::printf("viewer: %d frames in %.2f s = %.1f fps with full trails (%d robots, %.0f s trails, %zu zones, %dx%d)\n",
                    bench.frames, o.bench_seconds, bench.frames / o.bench_seconds, static_cast<int>(model->state().tracks.size()),
                    o.trail_seconds, model->footprints().size(), fb_w, fb_h);
        break;
      }
    } else {
      // At most 30 frames a second: the map needs no more, and the CPU is the nodes'.
      std::this_thread::sleep_until(now + std::chrono::milliseconds(33));
    }
  }
  ReleaseCameraPanelTexture();
  return status;
}

}  // namespace birdseye::viewer
