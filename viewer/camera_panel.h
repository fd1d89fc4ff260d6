#pragma once
// The viewer's camera panel: pick a node that serves its camera (birdseye-node --serve; from
// --camera or from the serve_endpoint of the NodeStatus heard on the feed, or typed), see its
// preview with the detected tags outlined (robots green, floor tags blue, with ids) and the
// registered floor drawn over it in orange (a 0.5 m grid and the surveyed floor tags projected
// through the node's zone file): when the registration is right the orange outlines sit on the
// blue ones. The model (endpoints, latest preview, zone, overlay) is plain code behind a
// CameraLink, so tests drive it without a network or a GPU; DrawCameraPanel draws it with
// Dear ImGui. Nothing here blocks the UI thread: previews are polled without waiting and the zone
// is fetched on a worker thread.
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/field/field_layout.h"
#include "core/messages/messages.h"
#include "core/messages/services.h"
#include "core/vision/zone.h"

namespace birdseye::viewer {

// The registered floor in a camera's raw (distorted) image, px of the camera's full size.
struct FloorOverlay {
  std::vector<std::vector<Eigen::Vector2d>> grid;  // polylines of the floor grid, each a run of points inside the image
  struct Tag {
    int id = 0;
    std::array<Eigen::Vector2d, 4> corners;  // libapriltag's order, as TagOutline
  };
  std::vector<Tag> tags;  // the layout's floor tags whose four corners are in the image
};

// Projects a floor grid (lines every spacing_m, over the zone's footprint rounded out to the
// spacing, sampled every spacing_m / 20 so lens distortion bends them) and the layout's floor
// tags through the zone's camera and pose. Pure.
FloorOverlay ProjectFloor(const vision::Zone& zone, const field::FieldLayout& layout, double spacing_m = 0.5);

// One preview as the panel shows it: the message (tags, full image size) and its decoded image.
struct PanelFrame {
  messages::Preview preview;
  cv::Mat image;  // BGR or grey, possibly smaller than preview.image_width x image_height
};

// The network behind the panel for one endpoint (remote::PreviewSubscriber and
// remote::CameraClient::Zone). Used from one thread at a time.
class CameraLink {
 public:
  virtual ~CameraLink() = default;
  // The newest preview that arrived since the last call, without waiting; nullopt when none
  // (with *why set when something went wrong, e.g. an undecodable JPEG).
  virtual std::optional<PanelFrame> Poll(std::string* why) = 0;
  // The node's zone file text, "" when the node runs camera-only; blocks up to the client's
  // timeout; nullopt with *why when the node does not answer.
  virtual std::optional<std::string> ZoneYaml(std::string* why) = 0;
};
// Opens a link to a node's --serve endpoint (tcp://HOST:5560). Called on the UI thread and on
// the zone fetch's worker threads, at the same time: it must be thread-safe.
using CameraLinkFactory = std::function<std::unique_ptr<CameraLink>(const std::string& endpoint)>;

// The factory over the camera client library (remote/camera_client.h).
CameraLinkFactory RemoteCameraLinks();

// What the panel shows. Not thread-safe: the UI thread owns it (the zone fetch runs on its own
// thread with its own link and hands back its result under a lock).
class CameraPanelModel {
 public:
  // endpoints: --camera; the first is selected. layout: the viewer's field, whose floor tags
  // the overlay projects.
  CameraPanelModel(std::vector<std::string> endpoints, field::FieldLayout layout, CameraLinkFactory factory);
  ~CameraPanelModel();
  CameraPanelModel(const CameraPanelModel&) = delete;
  CameraPanelModel& operator=(const CameraPanelModel&) = delete;

  // Adds the serve_endpoint of every status that has one (nodes heard on the feed).
  void AddDiscovered(const std::map<std::string, messages::NodeStatus>& statuses);
  // Shows this endpoint (added to the list when new): opens its link and starts fetching its
  // zone. Never blocks.
  void Select(const std::string& endpoint);
  // Fetches the zone again (after a re-calibration).
  void RefetchZone();
  // Takes the newest preview (never waits) and a finished zone fetch; true when a new frame
  // arrived.
  bool Poll();

  const std::vector<std::string>& endpoints() const { return endpoints_; }
  const std::string& selected() const { return selected_; }
  const std::optional<PanelFrame>& frame() const { return frame_; }
  const std::optional<vision::Zone>& zone() const { return zone_; }
  const std::optional<FloorOverlay>& overlay() const { return overlay_; }
  // One line for the panel: what is missing or wrong ("waiting for a preview from ...", "zone:
  // camera-only node, no floor grid", an error naming the endpoint), or the zone's figures.
  std::string status() const;
  // True while the zone is being fetched.
  bool fetching_zone() const { return fetch_ != nullptr; }
  // Whether there is anything to show (an endpoint known): the app shows the panel only then.
  bool active() const { return !endpoints_.empty(); }

 private:
  struct ZoneFetch {
    std::mutex mutex;
    bool done = false;
    std::optional<std::string> yaml;
    std::string why;
  };
  void StartZoneFetch();

  std::vector<std::string> endpoints_;
  field::FieldLayout layout_;
  CameraLinkFactory factory_;
  std::string selected_;
  std::unique_ptr<CameraLink> link_;
  std::optional<PanelFrame> frame_;
  std::optional<vision::Zone> zone_;
  std::optional<FloorOverlay> overlay_;
  std::string preview_error_, zone_error_;
  bool camera_only_ = false;
  std::shared_ptr<ZoneFetch> fetch_;
  std::vector<std::thread> fetchers_;  // joined on destruction (each ends within its client's timeout)
};

// Outline colours (tests look for them).
inline constexpr uint32_t kRobotOutlineColor = 0xFF00FF00;   // IM_COL32(0, 255, 0, 255): robots' tags
inline constexpr uint32_t kFloorOutlineColor = 0xFFFF8C3C;   // IM_COL32(60, 140, 255, 255): other detected tags
inline constexpr uint32_t kRegisteredColor = 0xFF00A0FF;     // IM_COL32(255, 160, 0, 255): grid and surveyed tags through the zone

// Draws the panel as an ImGui window at (left, top), width px: the node picker, an endpoint
// field, the preview with its outlines and the overlay, and the status line. Uploads a new
// preview into its texture when `new_frame`.
void DrawCameraPanel(CameraPanelModel* model, bool new_frame, float left, float top, float width);
// Releases the panel's texture (before the GL context goes).
void ReleaseCameraPanelTexture();

}  // namespace birdseye::viewer
