// Renders the preview of one reach: three panels, each an orthographic oblique view of the torso
// outline, the target cubes, the wrist path and the arm at one pose.
#include "maherp/sim/preview.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include <fmt/format.h>

#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/png.hpp"

namespace maherp::sim {
namespace {

// Viewer to the right of and slightly behind the shoulder (azimuth -110 deg, elevation 20 deg).
struct projection {
  vec3 right, up;
  double scale = 1, cx = 0, cy = 0;
  projection() {
    constexpr double deg = std::numbers::pi / 180.0;
    const double az = -110.0 * deg, el = 20.0 * deg;
    vec3 v(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    vec3 f = -v;
    right = f.cross(vec3::UnitZ()).normalized();
    up = right.cross(f).normalized();
  }
  Eigen::Vector2d raw(const vec3& p) const { return {p.dot(right), p.dot(up)}; }
  cv::Point2d operator()(const vec3& p) const {
    auto r = raw(p);
    return {cx + scale * r.x(), cy - scale * r.y()};
  }
};

cv::Point pt(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16))};
}

void line(cv::Mat& img, const projection& pr, const vec3& a, const vec3& b, const cv::Scalar& c,
          int w) {
  cv::line(img, pt(pr(a)), pt(pr(b)), c, w, cv::LINE_AA, 4);
}

void dot(cv::Mat& img, const projection& pr, const vec3& a, int r, const cv::Scalar& c) {
  cv::circle(img, pt(pr(a)), r * 16, c, cv::FILLED, cv::LINE_AA, 4);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, const cv::Scalar& c,
          int thick = 1) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, c, thick, cv::LINE_AA);
}

}  // namespace

std::optional<std::string> render_preview(const arm_model& arm, const reach_solution& s,
                                          const vec3& target,
                                          const std::array<target_volume, 3>& volumes,
                                          const std::string& title,
                                          const std::filesystem::path& out) {
  if (s.x.size() < 3) return "the reach to draw is empty";
  const int panel_w = 520, panel_h = 560, top = 56;
  cv::Mat img(panel_h + top, 3 * panel_w, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<vec3> path = wrist_path(arm, s);
  // Torso outline (right shoulder at the origin, body midline 18 cm to its left).
  const vec3 mid(0, 0.18, 0), left_shoulder(0, 0.36, 0), pelvis(0, 0.18, -0.50),
      head(0, 0.18, 0.22);
  // Fit every drawn point into a panel.
  projection pr;
  std::vector<vec3> pts = path;
  for (const auto& v : volumes)
    for (int c = 0; c < 8; ++c)
      pts.push_back(v.centre + 0.5 * v.side * vec3(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1));
  for (const state& x : s.x) pts.push_back(arm.elbow(joint_angles(x)));
  for (const vec3& p : {vec3::Zero().eval(), left_shoulder, pelvis, head}) pts.push_back(p);
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const vec3& p : pts) {
    auto r = pr.raw(p);
    x0 = std::min(x0, r.x());
    x1 = std::max(x1, r.x());
    y0 = std::min(y0, r.y());
    y1 = std::max(y1, r.y());
  }
  const double margin = 40;
  pr.scale = std::min((panel_w - 2 * margin) / (x1 - x0), (panel_h - 2 * margin - 30) / (y1 - y0));
  const std::size_t last = s.x.size() - 1;
  const std::array<std::size_t, 3> frames = {0, last / 2, last};
  const std::array<cv::Scalar, 3> cube_colour = {cv::Scalar(60, 140, 230), cv::Scalar(90, 170, 60),
                                                 cv::Scalar(200, 120, 60)};
  text(img, title, cv::Point(16, 36), 0.8, cv::Scalar(30, 30, 30), 2);
  for (int f = 0; f < 3; ++f) {
    const double ox = f * panel_w;
    pr.cx = ox + margin - pr.scale * x0;
    pr.cy = top + margin + 30 + pr.scale * y1;
    if (f > 0)
      cv::line(img, cv::Point(static_cast<int>(ox), top),
               cv::Point(static_cast<int>(ox), top + panel_h), cv::Scalar(210, 210, 210), 1);
    // Shoulder frame axes, 10 cm.
    line(img, pr, vec3::Zero(), vec3(0.1, 0, 0), cv::Scalar(40, 40, 220), 2);
    line(img, pr, vec3::Zero(), vec3(0, 0.1, 0), cv::Scalar(40, 160, 40), 2);
    line(img, pr, vec3::Zero(), vec3(0, 0, 0.1), cv::Scalar(200, 80, 40), 2);
    // Torso.
    const cv::Scalar body(185, 185, 185);
    line(img, pr, vec3::Zero(), left_shoulder, body, 6);
    line(img, pr, mid, pelvis, body, 6);
    cv::circle(img, pt(pr(head)), static_cast<int>(pr.scale * 0.09 * 16), body, 3, cv::LINE_AA, 4);
    // Target cubes.
    for (int c = 0; c < 3; ++c) {
      const auto& v = volumes[c];
      auto corner = [&](int i) {
        return vec3(v.centre + 0.5 * v.side * vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
      };
      for (int i = 0; i < 8; ++i)
        for (int b = 1; b < 8; b <<= 1)
          if (!(i & b)) line(img, pr, corner(i), corner(i | b), cube_colour[c], 2);
      auto at = pr(v.centre + vec3(0, -0.5 * v.side, 0.5 * v.side + 0.02));
      text(img, v.name, cv::Point(static_cast<int>(at.x) + 6, static_cast<int>(at.y)), 0.7,
           cube_colour[c], 2);
    }
    // Wrist path: all of it faint, the part travelled so far solid.
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      line(img, pr, path[k], path[k + 1],
           k < frames[f] ? cv::Scalar(30, 30, 30) : cv::Scalar(200, 200, 200),
           k < frames[f] ? 2 : 1);
    dot(img, pr, target, 5, cv::Scalar(200, 60, 20));
    // The arm.
    vec3 q = joint_angles(s.x[frames[f]]);
    vec3 e = arm.elbow(q), w = arm.wrist(q);
    line(img, pr, vec3::Zero(), e, cv::Scalar(40, 90, 200), 9);
    line(img, pr, e, w, cv::Scalar(40, 150, 230), 7);
    dot(img, pr, vec3::Zero(), 7, cv::Scalar(50, 50, 50));
    dot(img, pr, e, 6, cv::Scalar(50, 50, 50));
    dot(img, pr, w, 5, cv::Scalar(20, 20, 160));
    text(img, fmt::format("t = {:.2f} s", static_cast<double>(frames[f]) * sample_period),
         cv::Point(static_cast<int>(ox) + panel_w - 150, top + 30), 0.7, cv::Scalar(30, 30, 30), 2);
  }
  text(img,
       "x forward (red), y left (green), z up (blue); wrist marker (dark red), target (blue dot)",
       cv::Point(16, top + panel_h - 14), 0.5, cv::Scalar(90, 90, 90));
  const auto png =
      runtime::encode_png(img.data, img.cols, img.rows, img.step[0], runtime::pixel_format::bgr);
  if (!png.ok()) return "cannot encode the preview as PNG: " + png.error();
  return runtime::write_file_atomically(out, *png);
}

}  // namespace maherp::sim
