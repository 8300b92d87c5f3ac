// PNG pictures of a path document with OpenCV: a top view (E-N) and a side view (distance along
// the horizontal start->goal direction vs up). Obstacles are coloured by class with their threat
// zones (the obstacle grown by rho_i, Eq. 7), the RRT tree, the global (IRRT) path, the final
// path and the sub-goal escapes of G-APF.
#include "gapf/common/input_error.hpp"
#include "gapf/common/atomic_file.hpp"
#include "gapf/pipeline/coverage.hpp"
#include "gapf/pipeline/export.hpp"
#include "gapf/pipeline/run_params.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

namespace gapf::pipeline {
namespace {

// Colours (BGR), the same as the viewer's (pipeline/viewer/template/viewer.html).
cv::Scalar classColour(ObstacleClass c) {
  switch (c) {
    case ObstacleClass::Tree: return {0x57, 0x8b, 0x2e};
    case ObstacleClass::Pole: return {0xb4, 0x82, 0x46};
    case ObstacleClass::Sign: return {0x00, 0x8c, 0xff};
    case ObstacleClass::Building: return {0x6b, 0x7d, 0x8b};
  }
  return {128, 128, 128};
}
const cv::Scalar kPathColour{0, 0, 235};
const cv::Scalar kGlobalColour{255, 80, 30};
const cv::Scalar kCameraColour{0, 200, 200};  // the camera track (BGR: olive yellow)
const cv::Scalar kRawColour{150, 150, 0};
const cv::Scalar kTreeColour{168, 160, 154};
const cv::Scalar kSubGoalColour{208, 0, 208};
const cv::Scalar kStartColour{0, 160, 0};
const cv::Scalar kGoalColour{0, 0, 0};
const cv::Scalar kGridColour{228, 224, 220};
const cv::Scalar kTextColour{40, 30, 30};
const cv::Scalar kBackground{255, 255, 255};
const cv::Scalar kObservedColour{200, 236, 204};  // ground the frames observed (gapf run coverage)

constexpr int kShift = 4;  // sub-pixel bits for OpenCV drawing
constexpr double kSub = 1 << kShift;

struct Rect2 {
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0;
  double u1 = -std::numeric_limits<double>::infinity(), v1 = u1;
  void add(double u, double v) {
    u0 = std::min(u0, u);
    v0 = std::min(v0, v);
    u1 = std::max(u1, u);
    v1 = std::max(v1, v);
  }
  bool empty() const { return !(u1 >= u0 && v1 >= v0); }
};

// A 2D shape of an obstacle in one view: a disc or a rectangle (both grown by `grow` for the
// threat zone: a disc stays a disc, a rectangle becomes a rounded rectangle).
struct Shape2 {
  bool disc = true;
  double cu = 0, cv = 0;  // centre
  double r = 0;           // disc radius
  double hu = 0, hv = 0;  // rectangle half sizes
};

class View {
 public:
  enum Kind { Top, Side };
  View(Kind kind, const PathDocument& doc) : kind_(kind) {
    if (doc.start_W && doc.goal_W) {
      origin_ = *doc.start_W;
      Vec3 d = *doc.goal_W - *doc.start_W;
      d.z() = 0.0;
      if (d.norm() > 1e-6) dir_ = d.normalized();
    } else if (!doc.waypoints.empty()) {
      origin_ = doc.waypoints.front().p_W;
      Vec3 d = doc.waypoints.back().p_W - origin_;
      d.z() = 0.0;
      if (d.norm() > 1e-6) dir_ = d.normalized();
    }
  }
  cv::Point2d uv(const Vec3& p) const {
    if (kind_ == Top) return {p.x(), p.y()};
    return {(p - origin_).head<2>().dot(dir_.head<2>()), p.z()};
  }
  Shape2 shape(const gapf::Obstacle& o) const {
    Shape2 s;
    const cv::Point2d c = uv(o.p_W);
    s.cu = c.x;
    s.cv = c.y;
    switch (o.shape) {
      case gapf::Shape::Sphere: s.disc = true; s.r = o.radius; break;
      case gapf::Shape::Column:
        if (kind_ == Top) {
          s.disc = true;
          s.r = o.radius;
        } else {
          s.disc = false;
          s.hu = o.radius;
          s.hv = 0.5 * o.height;
          s.cv += 0.5 * o.height;
        }
        break;
      case gapf::Shape::Box:
        s.disc = false;
        if (kind_ == Top) {
          s.hu = o.half_extents.x();
          s.hv = o.half_extents.y();
        } else {
          s.hu = std::abs(o.half_extents.x() * dir_.x()) + std::abs(o.half_extents.y() * dir_.y());
          s.hv = o.half_extents.z();
        }
        break;
    }
    return s;
  }
  std::string uLabel() const { return kind_ == Top ? "E [m]" : "distance along start -> goal [m]"; }
  std::string vLabel() const { return kind_ == Top ? "N [m]" : "U [m]"; }
  std::string title() const { return kind_ == Top ? "top view (E-N)" : "side view (along start -> goal, up)"; }

 private:
  Kind kind_;
  Vec3 origin_ = Vec3::Zero();
  Vec3 dir_ = Vec3::UnitX();
};

// The polyline of the global path: the document's "global_path", else its waypoints of an RRT
// stage, else the tree branch that ends nearest the goal (the IRRT path G-APF takes its
// sub-goals from).
std::vector<Vec3> globalPath(const PathDocument& doc) {
  std::vector<Vec3> out;
  if (!doc.global_path.empty()) {
    for (const PathWaypoint& w : doc.global_path) out.push_back(w.p_W);
    return out;
  }
  for (const PathWaypoint& w : doc.waypoints)
    if (w.stage == "irrt" || w.stage == "rrt") out.push_back(w.p_W);
  if (out.size() >= 2) return out;
  out.clear();
  if (doc.tree.empty() || !doc.goal_W) return out;
  size_t best = 0;
  for (size_t i = 1; i < doc.tree.size(); ++i)
    if ((doc.tree[i].p_W - *doc.goal_W).squaredNorm() < (doc.tree[best].p_W - *doc.goal_W).squaredNorm()) best = i;
  for (int i = static_cast<int>(best), guard = 0; i >= 0 && guard <= static_cast<int>(doc.tree.size()); ++guard) {
    out.push_back(doc.tree[static_cast<size_t>(i)].p_W);
    i = doc.tree[static_cast<size_t>(i)].parent;
  }
  std::reverse(out.begin(), out.end());
  return out;
}

double niceStep(double span, int target_lines) {
  const double raw = span / std::max(1, target_lines);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

class Canvas {
 public:
  // `min_height`: the legend beside the plot needs it however flat the plot is (a 3 km line
  // seen from above is a few pixels high).
  Canvas(const Rect2& world, int size_px, int legend_w, int min_height) {
    const double span = std::max(world.u1 - world.u0, world.v1 - world.v0);
    scale_ = size_px / std::max(span, 1e-3);
    w_ = std::clamp(static_cast<int>(std::ceil((world.u1 - world.u0) * scale_)), 1, size_px);
    h_ = std::clamp(static_cast<int>(std::ceil((world.v1 - world.v0) * scale_)), 1, size_px);
    world_ = world;
    img = cv::Mat(std::max(kTop + h_ + kBottom, min_height), kLeft + w_ + kRight + legend_w, CV_8UC3, kBackground);
  }
  cv::Point px(double u, double v) const {
    return {static_cast<int>(std::lround((kLeft + (u - world_.u0) * scale_) * kSub)),
            static_cast<int>(std::lround((kTop + (world_.v1 - v) * scale_) * kSub))};
  }
  cv::Point px(const cv::Point2d& p) const { return px(p.x, p.y); }
  cv::Point pxInt(double u, double v) const {
    const cv::Point p = px(u, v);
    return {p.x >> kShift, p.y >> kShift};
  }
  int len(double metres) const { return static_cast<int>(std::lround(metres * scale_ * kSub)); }
  double scale() const { return scale_; }
  const Rect2& world() const { return world_; }
  int plotRight() const { return kLeft + w_; }
  int plotBottom() const { return kTop + h_; }

  void line(const cv::Point2d& a, const cv::Point2d& b, const cv::Scalar& c, int thickness) {
    cv::line(img, px(a), px(b), c, thickness, cv::LINE_AA, kShift);
  }
  void polyline(const std::vector<cv::Point2d>& pts, const cv::Scalar& c, int thickness) {
    for (size_t i = 1; i < pts.size(); ++i) line(pts[i - 1], pts[i], c, thickness);
  }
  // Filled (thickness < 0) or outlined shape grown by `grow` metres.
  void shape(cv::Mat& target, const Shape2& s, double grow, const cv::Scalar& c, int thickness) {
    if (s.disc) {
      cv::circle(target, px(s.cu, s.cv), std::max(1, len(s.r + grow)), c, thickness, cv::LINE_AA, kShift);
      return;
    }
    const double u0 = s.cu - s.hu, u1 = s.cu + s.hu, v0 = s.cv - s.hv, v1 = s.cv + s.hv;
    if (grow <= 0.0) {
      cv::rectangle(target, px(u0, v1), px(u1, v0), c, thickness, cv::LINE_AA, kShift);
      return;
    }
    // A rectangle grown by a disc: two rectangles and four corner discs (outline: four sides and
    // four quarter arcs).
    if (thickness < 0) {
      cv::rectangle(target, px(u0 - grow, v1), px(u1 + grow, v0), c, -1, cv::LINE_AA, kShift);
      cv::rectangle(target, px(u0, v1 + grow), px(u1, v0 - grow), c, -1, cv::LINE_AA, kShift);
      for (double u : {u0, u1})
        for (double v : {v0, v1}) cv::circle(target, px(u, v), len(grow), c, -1, cv::LINE_AA, kShift);
      return;
    }
    cv::line(target, px(u0 - grow, v0), px(u0 - grow, v1), c, thickness, cv::LINE_AA, kShift);
    cv::line(target, px(u1 + grow, v0), px(u1 + grow, v1), c, thickness, cv::LINE_AA, kShift);
    cv::line(target, px(u0, v0 - grow), px(u1, v0 - grow), c, thickness, cv::LINE_AA, kShift);
    cv::line(target, px(u0, v1 + grow), px(u1, v1 + grow), c, thickness, cv::LINE_AA, kShift);
    const cv::Size axes(len(grow), len(grow));
    // Image y points down: angles are clockwise from +u.
    cv::ellipse(target, px(u1, v1), axes, 0, 270, 360, c, thickness, cv::LINE_AA, kShift);
    cv::ellipse(target, px(u0, v1), axes, 0, 180, 270, c, thickness, cv::LINE_AA, kShift);
    cv::ellipse(target, px(u0, v0), axes, 0, 90, 180, c, thickness, cv::LINE_AA, kShift);
    cv::ellipse(target, px(u1, v0), axes, 0, 0, 90, c, thickness, cv::LINE_AA, kShift);
  }

  static constexpr int kLeft = 70, kRight = 24, kTop = 64, kBottom = 56;
  cv::Mat img;

 private:
  double scale_ = 1.0;
  int w_ = 0, h_ = 0;
  Rect2 world_;
};

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, const cv::Scalar& c = kTextColour,
          int thickness = 1) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, c, thickness, cv::LINE_AA);
}

std::string fmt1(double v, const char* f = "%.1f") {
  if (std::abs(v) < 1e-9) v = 0.0;  // no "-0" grid labels
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// What one view draws besides the document's obstacles and paths.
struct ViewData {
  std::vector<Vec3> global;   // the global path (globalPath)
  std::vector<Vec3> cameras;  // the camera track of a `gapf run` document, top view only
  std::vector<std::vector<Eigen::Vector2d>> footprints;  // the observed ground, top view only
};

ViewData viewData(const PathDocument& doc, View::Kind kind) {
  ViewData vd;
  vd.global = globalPath(doc);
  if (kind != View::Top) return vd;
  // path.json telemetry.camera_track_enu
  if (doc.json.is_object() && doc.json.contains("telemetry") && doc.json["telemetry"].is_object() &&
      doc.json["telemetry"].contains("camera_track_enu") && doc.json["telemetry"]["camera_track_enu"].is_array())
    for (const auto& c : doc.json["telemetry"]["camera_track_enu"])
      if (c.is_array() && c.size() == 3 && c[0].is_number() && c[1].is_number() && c[2].is_number())
        vd.cameras.emplace_back(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
  vd.footprints = footprintsFromJson(doc.json);
  return vd;
}

// Everything drawn, threat zones included, at least kMinSpan on each axis (a one-point path or a
// level line is still a picture), padded by 3%.
Rect2 viewExtent(const PathDocument& doc, const View& view, const ViewData& vd, const PlotConfig& cfg) {
  Rect2 world;
  auto addPoint = [&](const Vec3& p) {
    const cv::Point2d q = view.uv(p);
    world.add(q.x, q.y);
  };
  for (const Vec3& p : vd.cameras) addPoint(p);
  for (const PathWaypoint& w : doc.waypoints) addPoint(w.p_W);
  for (const Vec3& p : vd.global) addPoint(p);
  for (const PathWaypoint& w : doc.raw_path) addPoint(w.p_W);
  if (cfg.draw_tree)
    for (const PathTreeNode& n : doc.tree) addPoint(n.p_W);
  if (doc.start_W) addPoint(*doc.start_W);
  if (doc.goal_W) addPoint(*doc.goal_W);
  for (const PathObstacle& po : doc.obstacles) {
    const Shape2 s = view.shape(po.obstacle);
    const double g = (cfg.draw_threat_zones ? po.threat_distance : 0.0) + (s.disc ? s.r : 0.0);
    world.add(s.cu - s.hu - g, s.cv - s.hv - g);
    world.add(s.cu + s.hu + g, s.cv + s.hv + g);
  }
  if (world.empty()) world.add(0, 0);
  constexpr double kMinSpan = 2.0;
  for (auto [lo, hi] : {std::pair<double*, double*>{&world.u0, &world.u1}, {&world.v0, &world.v1}})
    if (*hi - *lo < kMinSpan) {
      const double mid = 0.5 * (*lo + *hi);
      *lo = mid - 0.5 * kMinSpan;
      *hi = mid + 0.5 * kMinSpan;
    }
  const double pad = 0.03 * std::max({world.u1 - world.u0, world.v1 - world.v0, 1.0});
  world.u0 -= pad;
  world.v0 -= pad;
  world.u1 += pad;
  world.v1 += pad;
  return world;
}

// Ground the used frames observed (a gapf run document's "coverage"), under everything else; the
// plot area outside it stays white. Footprints are cut at the plot's border.
void drawObservedGround(Canvas& canvas, const std::vector<std::vector<Eigen::Vector2d>>& footprints) {
  if (footprints.empty()) return;
  cv::Mat& img = canvas.img;
  const Rect2& world = canvas.world();
  cv::Mat layer = cv::Mat::zeros(img.size(), CV_8U);
  const double lim = 4.0 * std::max(world.u1 - world.u0, world.v1 - world.v0);
  for (const auto& poly : footprints) {
    std::vector<cv::Point> q;
    for (const auto& p : poly)
      q.push_back(canvas.px(std::clamp(p.x(), world.u0 - lim, world.u1 + lim), std::clamp(p.y(), world.v0 - lim, world.v1 + lim)));
    cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{q}, cv::Scalar(255), cv::LINE_8, kShift);
  }
  cv::Mat plot_area = cv::Mat::zeros(img.size(), CV_8U);
  cv::rectangle(plot_area, canvas.pxInt(world.u0, world.v1), canvas.pxInt(world.u1, world.v0), cv::Scalar(255), -1);
  cv::bitwise_and(layer, plot_area, layer);
  img.setTo(kObservedColour, layer);
}

// Grid lines with their labels, the plot's frame and the axis labels; returns the grid step [m].
double drawGridAndAxes(Canvas& canvas, const View& view) {
  cv::Mat& img = canvas.img;
  const Rect2& world = canvas.world();
  const double step = niceStep(std::max(world.u1 - world.u0, world.v1 - world.v0), 8);
  for (double u = std::ceil(world.u0 / step) * step; u <= world.u1; u += step) {
    cv::line(img, canvas.pxInt(u, world.v0), canvas.pxInt(u, world.v1), kGridColour, 1);
    const cv::Point at = canvas.pxInt(u, world.v0);
    text(img, fmt1(u, step < 1 ? "%.1f" : "%.0f"), {at.x - 10, at.y + 18}, 0.42);
  }
  for (double v = std::ceil(world.v0 / step) * step; v <= world.v1; v += step) {
    cv::line(img, canvas.pxInt(world.u0, v), canvas.pxInt(world.u1, v), kGridColour, 1);
    const cv::Point at = canvas.pxInt(world.u0, v);
    text(img, fmt1(v, step < 1 ? "%.1f" : "%.0f"), {at.x - 40, at.y + 5}, 0.42);
  }
  cv::rectangle(img, canvas.pxInt(world.u0, world.v1), canvas.pxInt(world.u1, world.v0), {150, 150, 150}, 1);
  text(img, view.uLabel(), {Canvas::kLeft + 8, canvas.plotBottom() + 44}, 0.5);
  text(img, view.vLabel(), {8, Canvas::kTop - 8}, 0.5);
  return step;
}

// Threat zones: translucent fill, then a thin outline, under the obstacles.
void drawThreatZones(Canvas& canvas, const View& view, const PathDocument& doc) {
  cv::Mat& img = canvas.img;
  cv::Mat layer = img.clone();
  for (const PathObstacle& po : doc.obstacles)
    canvas.shape(layer, view.shape(po.obstacle), po.threat_distance, classColour(po.obstacle.cls), -1);
  cv::addWeighted(layer, 0.16, img, 0.84, 0.0, img);
  for (const PathObstacle& po : doc.obstacles)
    canvas.shape(img, view.shape(po.obstacle), po.threat_distance, classColour(po.obstacle.cls), 1);
}

void drawRrtTree(Canvas& canvas, const View& view, const PathDocument& doc) {
  for (const PathTreeNode& n : doc.tree)
    if (n.parent >= 0)  // crisp one-pixel lines: a hundred anti-aliased ones read as grey haze
      cv::line(canvas.img, canvas.px(view.uv(doc.tree[static_cast<size_t>(n.parent)].p_W)), canvas.px(view.uv(n.p_W)),
               kTreeColour, 1, cv::LINE_8, kShift);
}

// Nearly opaque fills with darker outlines.
void drawObstacles(Canvas& canvas, const View& view, const PathDocument& doc) {
  cv::Mat& img = canvas.img;
  cv::Mat layer = img.clone();
  for (const PathObstacle& po : doc.obstacles)
    canvas.shape(layer, view.shape(po.obstacle), 0.0, classColour(po.obstacle.cls), -1);
  cv::addWeighted(layer, 0.85, img, 0.15, 0.0, img);
  for (const PathObstacle& po : doc.obstacles)
    canvas.shape(img, view.shape(po.obstacle), 0.0, classColour(po.obstacle.cls) * 0.6, 1);
}

void drawCameraTrack(Canvas& canvas, const View& view, const std::vector<Vec3>& cameras) {
  std::vector<cv::Point2d> cam2;
  for (const Vec3& p : cameras) cam2.push_back(view.uv(p));
  canvas.polyline(cam2, kCameraColour, 1);
  for (const auto& q : cam2) cv::circle(canvas.img, canvas.pxInt(q.x, q.y), 3, kCameraColour, -1, cv::LINE_AA);
}

void drawGlobalPath(Canvas& canvas, const View& view, const std::vector<Vec3>& global) {
  std::vector<cv::Point2d> g2;
  for (const Vec3& p : global) g2.push_back(view.uv(p));
  canvas.polyline(g2, kGlobalColour, 2);
}

// The planner's own path (before post-processing, when the document carries it) with its sub-goal
// stretches in the escape colour and each escape's start marked; the final path on top; then start
// and goal. Returns the number of sub-goal escapes.
int drawPlannedPath(Canvas& canvas, const View& view, const PathDocument& doc) {
  cv::Mat& img = canvas.img;
  const auto& wps = doc.waypoints;
  const bool has_raw = !doc.raw_path.empty();
  const std::vector<PathWaypoint>& stages = has_raw ? doc.raw_path : wps;
  for (size_t i = 1; i < stages.size(); ++i) {
    const bool escape = stages[i].stage == "sub-goal";
    if (!has_raw && !escape) continue;
    canvas.line(view.uv(stages[i - 1].p_W), view.uv(stages[i].p_W), escape ? kSubGoalColour : kRawColour, 2);
  }
  for (size_t i = 1; i < wps.size(); ++i) {
    if (!has_raw && wps[i].stage == "sub-goal") continue;
    canvas.line(view.uv(wps[i - 1].p_W), view.uv(wps[i].p_W), kPathColour, has_raw ? 3 : 2);
  }
  int escapes = 0;
  for (size_t i = 0; i < stages.size(); ++i) {
    if (stages[i].stage != "sub-goal" || (i > 0 && stages[i - 1].stage == "sub-goal")) continue;
    ++escapes;
    const cv::Point2d q = view.uv(stages[i].p_W);
    cv::drawMarker(img, canvas.pxInt(q.x, q.y), kSubGoalColour, cv::MARKER_DIAMOND, 14, 2, cv::LINE_AA);
  }
  if (doc.start_W) {
    const cv::Point2d q = view.uv(*doc.start_W);
    cv::circle(img, canvas.pxInt(q.x, q.y), 7, kStartColour, -1, cv::LINE_AA);
  }
  if (doc.goal_W) {
    const cv::Point2d q = view.uv(*doc.goal_W);
    cv::drawMarker(img, canvas.pxInt(q.x, q.y), kGoalColour, cv::MARKER_STAR, 18, 2, cv::LINE_AA);
  }
  return escapes;
}

void drawTitle(cv::Mat& img, const PathDocument& doc, const View& view, int escapes) {
  const std::string name = doc.name.empty() ? std::string("path") : doc.name;
  text(img, name + " - " + view.title(), {Canvas::kLeft, 24}, 0.65, kTextColour, 2);
  std::string sub = (doc.planner.empty() ? std::string() : doc.planner + ", ") + (doc.status.empty() ? "" : doc.status + ", ") +
                    std::to_string(doc.waypoints.size()) + " waypoints, length " + fmt1(doc.length_m) + " m, clearance " +
                    fmt1(doc.min_clearance_m, "%.2f") + " m, " + std::to_string(escapes) + " sub-goal escape" +
                    (escapes == 1 ? "" : "s");
  text(img, sub, {Canvas::kLeft, 46}, 0.45);
}

constexpr int kLegendW = 230;
constexpr int kLegendEntries = 16;  // every entry drawLegend may draw, and the grid line

// Beside the plot: a swatch and a label per layer drawn, then the grid step.
void drawLegend(Canvas& canvas, const PathDocument& doc, const ViewData& vd, const PlotConfig& cfg, double step) {
  cv::Mat& img = canvas.img;
  const bool has_raw = !doc.raw_path.empty();
  int y = Canvas::kTop + 10;
  const int x = canvas.plotRight() + 16;
  auto entry = [&](const std::string& label, auto&& swatch) {
    swatch(cv::Point(x, y));
    text(img, label, {x + 34, y + 5}, 0.45);
    y += 24;
  };
  if (!vd.footprints.empty())
    entry("observed ground", [&](cv::Point p) {
      cv::rectangle(img, {p.x, p.y - 7}, {p.x + 24, p.y + 7}, kObservedColour, -1);
    });
  for (ObstacleClass c : kAllObstacleClasses)
    entry(std::string(toString(c)), [&](cv::Point p) {
      cv::rectangle(img, {p.x, p.y - 7}, {p.x + 24, p.y + 7}, classColour(c), -1);
    });
  entry("threat zone (rho, Eq. 7)", [&](cv::Point p) {
    cv::Mat roi = img(cv::Rect(p.x, p.y - 7, 25, 15) & cv::Rect(0, 0, img.cols, img.rows));
    cv::Mat tint(roi.size(), roi.type(), classColour(ObstacleClass::Tree));
    cv::addWeighted(tint, 0.16, roi, 0.84, 0.0, roi);
    cv::rectangle(img, {p.x, p.y - 7}, {p.x + 24, p.y + 7}, classColour(ObstacleClass::Tree), 1);
  });
  if (cfg.draw_tree && !doc.tree.empty())
    entry("RRT tree", [&](cv::Point p) { cv::line(img, {p.x, p.y}, {p.x + 24, p.y}, kTreeColour, 1, cv::LINE_AA); });
  if (vd.global.size() >= 2)
    entry("global path (IRRT)", [&](cv::Point p) { cv::line(img, {p.x, p.y}, {p.x + 24, p.y}, kGlobalColour, 2, cv::LINE_AA); });
  if (has_raw)
    entry("G-APF path (before post)", [&](cv::Point p) { cv::line(img, {p.x, p.y}, {p.x + 24, p.y}, kRawColour, 2, cv::LINE_AA); });
  entry("final path", [&](cv::Point p) { cv::line(img, {p.x, p.y}, {p.x + 24, p.y}, kPathColour, has_raw ? 3 : 2, cv::LINE_AA); });
  entry("sub-goal escape", [&](cv::Point p) {
    cv::line(img, {p.x, p.y}, {p.x + 24, p.y}, kSubGoalColour, 2, cv::LINE_AA);
    cv::drawMarker(img, {p.x + 4, p.y}, kSubGoalColour, cv::MARKER_DIAMOND, 12, 2, cv::LINE_AA);
  });
  if (!vd.cameras.empty())
    entry("camera track", [&](cv::Point p) {
      cv::line(img, {p.x, p.y}, {p.x + 24, p.y}, kCameraColour, 1, cv::LINE_AA);
      cv::circle(img, {p.x + 12, p.y}, 3, kCameraColour, -1, cv::LINE_AA);
    });
  entry("start", [&](cv::Point p) { cv::circle(img, {p.x + 12, p.y}, 6, kStartColour, -1, cv::LINE_AA); });
  entry("goal", [&](cv::Point p) { cv::drawMarker(img, {p.x + 12, p.y}, kGoalColour, cv::MARKER_STAR, 16, 2, cv::LINE_AA); });
  y += 8;
  text(img, "grid " + fmt1(step, step < 1 ? "%.1f" : "%.0f") + " m", {x, y}, 0.45);
}

cv::Mat drawView(const PathDocument& doc, View::Kind kind, const PlotConfig& cfg) {
  const View view(kind, doc);
  const ViewData vd = viewData(doc, kind);
  Canvas canvas(viewExtent(doc, view, vd, cfg), cfg.size_px, kLegendW, Canvas::kTop + 10 + 24 * kLegendEntries + 16);
  // Back to front.
  drawObservedGround(canvas, vd.footprints);
  const double step = drawGridAndAxes(canvas, view);
  if (cfg.draw_threat_zones && !doc.obstacles.empty()) drawThreatZones(canvas, view, doc);
  if (cfg.draw_tree) drawRrtTree(canvas, view, doc);
  if (!doc.obstacles.empty()) drawObstacles(canvas, view, doc);
  drawCameraTrack(canvas, view, vd.cameras);
  drawGlobalPath(canvas, view, vd.global);
  const int escapes = drawPlannedPath(canvas, view, doc);
  drawTitle(canvas.img, doc, view, escapes);
  drawLegend(canvas, doc, vd, cfg, step);
  return canvas.img;
}

void writePng(const std::filesystem::path& file, const cv::Mat& img) {
  std::vector<uchar> buf;
  // Level 9: these pictures are committed and shown in READMEs; encoding time is irrelevant.
  if (!cv::imencode(".png", img, buf, {cv::IMWRITE_PNG_COMPRESSION, 9})) throw std::runtime_error(file.string() + ": PNG encoding failed");
  writeFileAtomically(file, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace

PlotFiles plotPath(const PathDocument& doc, const std::filesystem::path& out_dir, const PlotConfig& config,
                   const std::string& stem) {
  checkParams(config, "plot");
  std::string base = stem.empty() ? doc.name : stem;
  if (base.empty()) base = "path";
  PlotFiles files{out_dir / (base + "-top.png"), out_dir / (base + "-side.png")};
  // Both drawn before either is written: a failure leaves neither picture.
  const cv::Mat top = drawView(doc, View::Top, config);
  const cv::Mat side = drawView(doc, View::Side, config);
  writePng(files.top, top);
  writePng(files.side, side);
  return files;
}

}  // namespace gapf::pipeline
