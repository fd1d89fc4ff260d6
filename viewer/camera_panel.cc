#include "viewer/camera_panel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#define GL_SILENCE_DEPRECATION
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <opencv2/imgproc.hpp>

#include "core/util/config_error.h"
#include "remote/camera_client.h"
#include "viewer/model.h"

namespace birdseye::viewer {

FloorOverlay ProjectFloor(const vision::Zone& zone, const field::FieldLayout& layout, double spacing_m) {
  FloorOverlay out;
  const geometry::Isometry3 camera_from_polygon = zone.polygon_from_camera.inverse();
  const auto& cam = zone.camera;
  auto project = [&](const Eigen::Vector3d& p) -> std::optional<Eigen::Vector2d> {
    const auto px = cam.Project(camera_from_polygon * p);
    if (!px || px->x() < -0.5 || px->y() < -0.5 || px->x() > cam.width - 0.5 || px->y() > cam.height - 0.5) return std::nullopt;
    return px;
  };
  const auto footprint = ZoneFootprint(zone);
  if (footprint.empty() || !(spacing_m > 0)) return out;
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const auto& p : footprint) {
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  }
  x0 = std::floor(x0 / spacing_m) * spacing_m, y0 = std::floor(y0 / spacing_m) * spacing_m;
  x1 = std::ceil(x1 / spacing_m) * spacing_m, y1 = std::ceil(y1 / spacing_m) * spacing_m;
  const double step = spacing_m / 20;
  // A line from a to b, broken where it leaves the image.
  auto line = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    std::vector<Eigen::Vector2d> run;
    for (int i = 0; i <= n; ++i) {
      const auto px = project(a + (b - a) * (static_cast<double>(i) / n));
      if (px) {
        run.push_back(*px);
      } else if (!run.empty()) {
        if (run.size() >= 2) out.grid.push_back(run);
        run.clear();
      }
    }
    if (run.size() >= 2) out.grid.push_back(run);
  };
  for (double x = x0; x <= x1 + 1e-9; x += spacing_m) line({x, y0, 0}, {x, y1, 0});
  for (double y = y0; y <= y1 + 1e-9; y += spacing_m) line({x0, y, 0}, {x1, y, 0});
  for (const auto& t : layout.floor_tags) {
    const auto corners = layout.KnownTagCorners(t.id);
    if (!corners) continue;
    FloorOverlay::Tag tag;
    tag.id = t.id;
    bool inside = true;
    for (int i = 0; i < 4 && inside; ++i) {
      const auto px = project((*corners)[i]);
      inside = px.has_value();
      if (px) tag.corners[i] = *px;
    }
    if (inside) out.tags.push_back(tag);
  }
  return out;
}

namespace {

// The camera client library behind the panel: the preview subscriber polled without waiting,
// the zone fetched with a CameraClient (on the model's worker thread).
class RemoteLink : public CameraLink {
 public:
  explicit RemoteLink(const std::string& endpoint) : endpoint_(endpoint), preview_(endpoint) {}
  std::optional<PanelFrame> Poll(std::string* why) override {
    std::optional<PanelFrame> newest;
    // Drain what arrived: only the newest is shown.
    for (int i = 0; i < 16; ++i) {
      std::string reason;
      auto f = preview_.Next(0, &reason);
      if (!f) {
        if (preview_.malformed() != malformed_) {
          malformed_ = preview_.malformed();
          *why = reason;
        }
        break;
      }
      newest = PanelFrame{std::move(f->preview), std::move(f->image)};
    }
    return newest;
  }
  std::optional<std::string> ZoneYaml(std::string* why) override {
    remote::CameraClientOptions o;
    o.endpoint = endpoint_;
    remote::CameraClient client(o);
    const auto z = client.Zone(why);
    if (!z) return std::nullopt;
    return z->zone_yaml;
  }

 private:
  std::string endpoint_;
  remote::PreviewSubscriber preview_;
  uint64_t malformed_ = 0;
};

}  // namespace

CameraLinkFactory RemoteCameraLinks() {
  return [](const std::string& endpoint) -> std::unique_ptr<CameraLink> { return std::make_unique<RemoteLink>(endpoint); };
}

CameraPanelModel::CameraPanelModel(std::vector<std::string> endpoints, field::FieldLayout layout, CameraLinkFactory factory)
    : layout_(std::move(layout)), factory_(std::move(factory)) {
  for (const auto& e : endpoints) {
    if (std::find(endpoints_.begin(), endpoints_.end(), e) == endpoints_.end()) endpoints_.push_back(e);
  }
  if (!endpoints_.empty()) Select(endpoints_.front());
}

CameraPanelModel::~CameraPanelModel() {
  for (auto& t : fetchers_) t.join();
}

void CameraPanelModel::AddDiscovered(const std::map<std::string, messages::NodeStatus>& statuses) {
  for (const auto& [id, s] : statuses) {
    if (s.serve_endpoint.empty()) continue;
    if (std::find(endpoints_.begin(), endpoints_.end(), s.serve_endpoint) != endpoints_.end()) continue;
    endpoints_.push_back(s.serve_endpoint);
    if (selected_.empty()) Select(s.serve_endpoint);
  }
}

void CameraPanelModel::Select(const std::string& endpoint) {
  if (endpoint.empty() || endpoint == selected_) return;
  if (std::find(endpoints_.begin(), endpoints_.end(), endpoint) == endpoints_.end()) endpoints_.push_back(endpoint);
  selected_ = endpoint;
  frame_.reset();
  zone_.reset();
  overlay_.reset();
  preview_error_.clear();
  zone_error_.clear();
  camera_only_ = false;
  link_.reset();
  try {
    link_ = factory_(endpoint);
  } catch (const std::exception& e) {
    preview_error_ = e.what();
  }
  StartZoneFetch();
}

void CameraPanelModel::RefetchZone() {
  if (!selected_.empty()) StartZoneFetch();
}

void CameraPanelModel::StartZoneFetch() {
  auto fetch = std::make_shared<ZoneFetch>();
  fetch_ = fetch;
  const std::string endpoint = selected_;
  CameraLinkFactory factory = factory_;
  fetchers_.emplace_back([fetch, endpoint, factory] {
    std::optional<std::string> yaml;
    std::string why;
    try {
      auto link = factory(endpoint);  // its own sockets: the UI thread's link stays the UI's
      yaml = link->ZoneYaml(&why);
    } catch (const std::exception& e) {
      why = e.what();
    }
    std::lock_guard<std::mutex> lock(fetch->mutex);
    fetch->yaml = yaml;
    fetch->why = why;
    fetch->done = true;
  });
}

bool CameraPanelModel::Poll() {
  if (fetch_) {
    std::optional<std::string> yaml;
    std::string why;
    bool done = false;
    {
      std::lock_guard<std::mutex> lock(fetch_->mutex);
      done = fetch_->done;
      yaml = fetch_->yaml;
      why = fetch_->why;
    }
    if (done) {
      fetch_.reset();
      zone_error_.clear();
      camera_only_ = false;
      if (!yaml) {
        zone_error_ = "zone: " + why;
      } else if (yaml->empty()) {
        camera_only_ = true;
        zone_.reset();
        overlay_.reset();
      } else {
        try {
          zone_ = vision::ParseZone(*yaml, selected_ + " zone");
          overlay_ = ProjectFloor(*zone_, layout_);
        } catch (const std::exception& e) {
          zone_error_ = e.what();
          zone_.reset();
          overlay_.reset();
        }
      }
    }
  }
  if (!link_) return false;
  std::string why;
  auto f = link_->Poll(&why);
  if (!why.empty()) preview_error_ = why;
  if (!f) return false;
  preview_error_.clear();
  frame_ = std::move(f);
  return true;
}

std::string CameraPanelModel::status() const {
  char text[256];
  if (selected_.empty()) return "no camera: give --camera tcp://HOST:5560 or type one";
  if (!preview_error_.empty()) return selected_ + ": " + preview_error_;
  if (!frame_) return "waiting for a preview from " + selected_ + " (birdseye-node --serve)";
  const auto& p = frame_->preview;
  std::string s = p.node_id + " frame " + std::to_string(p.seq) + ", " + std::to_string(p.tags.size()) + " tags";
  if (!zone_error_.empty()) return s + "; " + zone_error_;
  if (fetch_ && !zone_) return s + "; fetching the zone";
  if (camera_only_) return s + "; camera-only node (no zone file): no floor grid";
  if (zone_) {
    if (static_cast<uint32_t>(zone_->camera.width) != p.image_width || static_cast<uint32_t>(zone_->camera.height) != p.image_height) {
      std::snprintf(text, sizeof(text), "; zone camera %dx%d but frames are %ux%u: grid not drawn", zone_->camera.width,
                    zone_->camera.height, p.image_width, p.image_height);
      return s + text;
    }
    std::snprintf(text, sizeof(text), "; zone %s (%s), %zu tags used, RMS %.2f px", zone_->name.c_str(), zone_->calibration_id.c_str(),
                  zone_->tags_used.size(), zone_->residual_px);
    return s + text;
  }
  return s;
}

namespace {

GLuint g_texture = 0;
int g_texture_w = 0, g_texture_h = 0;

void Upload(const cv::Mat& image) {
  cv::Mat rgba;
  if (image.channels() == 1) {
    cv::cvtColor(image, rgba, cv::COLOR_GRAY2RGBA);
  } else {
    cv::cvtColor(image, rgba, cv::COLOR_BGR2RGBA);
  }
  if (!g_texture) glGenTextures(1, &g_texture);
  glBindTexture(GL_TEXTURE_2D, g_texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, rgba.cols, rgba.rows, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  g_texture_w = rgba.cols;
  g_texture_h = rgba.rows;
}

}  // namespace

void ReleaseCameraPanelTexture() {
  if (g_texture) glDeleteTextures(1, &g_texture);
  g_texture = 0;
}

void DrawCameraPanel(CameraPanelModel* model, bool new_frame, float left, float top, float width) {
  if (new_frame && model->frame() && !model->frame()->image.empty()) Upload(model->frame()->image);
  ImGui::SetNextWindowPos(ImVec2(left, top), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, 0), ImGuiCond_Always);
  ImGui::Begin("Camera", nullptr, ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::SetNextItemWidth(width * 0.45f);
  if (ImGui::BeginCombo("##node", model->selected().empty() ? "(pick a node)" : model->selected().c_str())) {
    for (const auto& e : model->endpoints()) {
      if (ImGui::Selectable(e.c_str(), e == model->selected())) model->Select(e);
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  static char typed[128] = "tcp://";
  ImGui::SetNextItemWidth(width * 0.3f);
  const bool enter = ImGui::InputText("##endpoint", typed, sizeof(typed), ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("show") || enter) && std::string(typed).size() > 6) model->Select(typed);
  ImGui::SameLine();
  if (ImGui::Button("zone")) model->RefetchZone();
  const auto& frame = model->frame();
  if (frame && g_texture && frame->preview.image_width > 0) {
    const auto& p = frame->preview;
    const float image_w = width - 2 * ImGui::GetStyle().WindowPadding.x;
    const float scale = image_w / p.image_width;  // screen px per full-size image px
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(g_texture)), ImVec2(image_w, scale * p.image_height));
    ImDrawList* dl = ImGui::GetWindowDrawList();
    // Raw pixel (0, 0) is the centre of the first pixel: its screen point is half a pixel in.
    auto at = [&](double u, double v) { return ImVec2(origin.x + scale * static_cast<float>(u + 0.5), origin.y + scale * static_cast<float>(v + 0.5)); };
    const auto& overlay = model->overlay();
    const bool sizes_agree = model->zone() && static_cast<uint32_t>(model->zone()->camera.width) == p.image_width &&
                             static_cast<uint32_t>(model->zone()->camera.height) == p.image_height;
    if (overlay && sizes_agree) {
      for (const auto& run : overlay->grid) {
        std::vector<ImVec2> pts;
        for (const auto& q : run) pts.push_back(at(q.x(), q.y()));
        dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), kRegisteredColor, 0, 1.0f);
      }
      for (const auto& t : overlay->tags) {
        ImVec2 pts[4];
        for (int i = 0; i < 4; ++i) pts[i] = at(t.corners[i].x(), t.corners[i].y());
        dl->AddPolyline(pts, 4, kRegisteredColor, ImDrawFlags_Closed, 1.5f);
      }
    }
    for (const auto& t : p.tags) {
      if (t.corners_px.size() != 8) continue;
      ImVec2 pts[4];
      for (int i = 0; i < 4; ++i) pts[i] = at(t.corners_px[2 * i], t.corners_px[2 * i + 1]);
      const ImU32 colour = t.robot ? kRobotOutlineColor : kFloorOutlineColor;
      dl->AddPolyline(pts, 4, colour, ImDrawFlags_Closed, 2.0f);
      char id[16];
      std::snprintf(id, sizeof(id), "%d", t.tag);
      dl->AddText(ImVec2(pts[3].x + 2, pts[3].y - 14), colour, id);
    }
  } else {
    ImGui::Dummy(ImVec2(width - 20, 40));
  }
  ImGui::TextWrapped("%s", model->status().c_str());
  ImGui::TextColored(ImVec4(1.0f, 0.63f, 0.0f, 1.0f), "orange: floor grid (0.5 m) and surveyed tags through the zone file");
  ImGui::End();
}

}  // namespace birdseye::viewer
