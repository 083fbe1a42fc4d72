#include "cad/line_drawing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "cad/file_io.h"

namespace palletlab::cad {
namespace {

// Orthographic camera: image x right, image y down, depth along the view direction.
struct OrthoView {
  Eigen::Matrix3d view_from_part;  // rows: image x, image y, depth
  Eigen::Vector2d offset_px;
  double scale_px_per_mm = 1.0;

  Eigen::Vector3d Project(const Eigen::Vector3d& point_mm) const {
    const Eigen::Vector3d v = view_from_part * point_mm;
    return {
        offset_px.x() + scale_px_per_mm * v.x(), offset_px.y() + scale_px_per_mm * v.y(), v.z()};
  }
};

OrthoView FitView(const LineDrawingOptions& options, const TriangleMesh& mesh) {
  const Eigen::Vector3d forward = options.view_direction.normalized();
  // Keep the part's +z pointing up in the picture.
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitX();
  right.normalize();
  const Eigen::Vector3d down = forward.cross(right);
  OrthoView view;
  view.view_from_part.row(0) = right.transpose();
  view.view_from_part.row(1) = down.transpose();
  view.view_from_part.row(2) = forward.transpose();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector3d& p : mesh.vertices_mm) {
    const Eigen::Vector3d v = view.view_from_part * p;
    lo = lo.cwiseMin(v.head<2>());
    hi = hi.cwiseMax(v.head<2>());
  }
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-9);
  view.scale_px_per_mm = std::min((options.width_px - 2 * options.margin_px) / extent.x(),
                                  (options.height_px - 2 * options.margin_px) / extent.y());
  const Eigen::Vector2d centre_mm = (lo + hi) / 2;
  view.offset_px = Eigen::Vector2d(options.width_px / 2.0, options.height_px / 2.0) -
                   view.scale_px_per_mm * centre_mm;
  return view;
}

// Rasterises the triangles into a depth buffer and a grey shading (OpenCV draws lines but has no
// z-buffer, so this is the one hand-written piece).
void Rasterise(const OrthoView& view,
               const TriangleMesh& mesh,
               const Eigen::Vector3d& forward,
               std::vector<double>& depth,
               cv::Mat& image) {
  const int width = image.cols;
  const int height = image.rows;
  const Eigen::Vector3d light = (-forward + Eigen::Vector3d(0.3, 0.2, 0.8)).normalized();
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const Eigen::Vector3d normal = TriangleNormal(mesh, t);
    if (normal.isZero()) continue;
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Eigen::Vector3d a = view.Project(mesh.vertices_mm[tri[0]]);
    const Eigen::Vector3d b = view.Project(mesh.vertices_mm[tri[1]]);
    const Eigen::Vector3d c = view.Project(mesh.vertices_mm[tri[2]]);
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12) continue;
    const double shade = 0.35 + 0.55 * std::abs(normal.dot(light));
    const auto grey = static_cast<std::uint8_t>(std::clamp(255.0 * shade, 0.0, 255.0));
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 =
        std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 =
        std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        // Barycentric coordinates of the pixel centre.
        const double w0 = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
        const double w1 = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
        double& stored = depth[static_cast<size_t>(y) * width + x];
        if (z < stored) {
          stored = z;
          image.at<cv::Vec3b>(y, x) = cv::Vec3b(grey, grey, grey);
        }
      }
    }
  }
}

bool IsVisible(const std::vector<double>& depth,
               int width,
               int height,
               const Eigen::Vector3d& p,
               double tolerance) {
  // A feature point is visible when nothing in its 3×3 neighbourhood of the z-buffer lies clearly
  // in front of it (edges sit on the border between faces, so one pixel is not enough).
  const int cx = static_cast<int>(std::lround(p.x()));
  const int cy = static_cast<int>(std::lround(p.y()));
  double nearest = std::numeric_limits<double>::infinity();
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = cx + dx;
      const int y = cy + dy;
      if (x < 0 || y < 0 || x >= width || y >= height) continue;
      nearest = std::min(nearest, depth[static_cast<size_t>(y) * width + x]);
    }
  }
  return p.z() <= nearest + tolerance;
}

// Draws the 3-D polyline `points_mm` with per-sample visibility.
void DrawFeature(const OrthoView& view,
                 const std::vector<double>& depth,
                 const std::vector<Eigen::Vector3d>& points_mm,
                 const cv::Scalar& colour,
                 bool dotted,
                 const LineDrawingOptions& options,
                 cv::Mat& image) {
  // Depth slack of about 3 px, in mm: a steep face changes depth by more than a pixel per pixel.
  const double tolerance = 3.0 / view.scale_px_per_mm;
  const cv::Scalar hidden = 0.35 * colour + 0.65 * cv::Scalar(255, 255, 255);
  int sample = 0;
  for (size_t i = 0; i + 1 < points_mm.size(); ++i) {
    const Eigen::Vector3d a = view.Project(points_mm[i]);
    const Eigen::Vector3d b = view.Project(points_mm[i + 1]);
    const int steps =
        std::max(1, static_cast<int>(std::ceil((b - a).head<2>().norm() / options.sample_step_px)));
    for (int s = 0; s < steps; ++s, ++sample) {
      const Eigen::Vector3d p = a + (b - a) * (s + 0.5) / steps;
      const Eigen::Vector3d q0 = a + (b - a) * static_cast<double>(s) / steps;
      const Eigen::Vector3d q1 = a + (b - a) * static_cast<double>(s + 1) / steps;
      if (dotted && (sample / 4) % 2 == 1) continue;
      const bool visible = IsVisible(depth, image.cols, image.rows, p, tolerance);
      if (!visible && !options.show_hidden) continue;
      cv::line(image,
               cv::Point2d(q0.x(), q0.y()),
               cv::Point2d(q1.x(), q1.y()),
               visible ? colour : hidden,
               visible ? 2 : 1,
               cv::LINE_AA);
    }
  }
}

std::vector<Eigen::Vector3d> CirclePoints(const Circle3d& circle, int segments) {
  Eigen::Vector3d u = circle.normal.unitOrthogonal();
  const Eigen::Vector3d v = circle.normal.normalized().cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k <= segments; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / segments;
    points.push_back(circle.centre_mm +
                     circle.radius_mm * (std::cos(angle) * u + std::sin(angle) * v));
  }
  return points;
}

}  // namespace

void LineDrawingOptions::Check() const {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    throw std::invalid_argument(
        "LineDrawingOptions: width_px and height_px must lie in [16, 8192]");
  }
  if (!view_direction.allFinite() || view_direction.norm() < 1e-9) {
    throw std::invalid_argument("LineDrawingOptions: view_direction must be a non-zero vector");
  }
  if (!(margin_px >= 0 && 2 * margin_px < std::min(width_px, height_px))) {
    throw std::invalid_argument(
        "LineDrawingOptions: margin_px must be >= 0 and leave room to draw");
  }
  if (!(sample_step_px > 0.0))
    throw std::invalid_argument("LineDrawingOptions: sample_step_px must be > 0");
}

RgbImage DrawLineDrawing(const LineDrawingOptions& options,
                         const TriangleMesh& mesh,
                         const WireframeModel& model) {
  options.Check();
  if (mesh.vertices_mm.empty()) throw std::invalid_argument("DrawLineDrawing: the mesh is empty");
  const OrthoView view = FitView(options, mesh);
  cv::Mat image(options.height_px, options.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> depth(static_cast<size_t>(options.width_px) * options.height_px,
                            std::numeric_limits<double>::infinity());
  Rasterise(view, mesh, options.view_direction.normalized(), depth, image);

  // Colours in OpenCV's BGR order.
  const cv::Scalar edge_colour(40, 40, 40), seam_colour(200, 120, 0), circle_colour(30, 30, 200);
  for (const WireframeEdge& e : model.edges) {
    DrawFeature(view,
                depth,
                {model.vertices_mm[e.start], model.vertices_mm[e.end]},
                e.seam ? seam_colour : edge_colour,
                e.seam,
                options,
                image);
  }
  for (const Circle3d& c : model.circles) {
    const int segments = std::clamp(static_cast<int>(c.radius_mm * view.scale_px_per_mm), 24, 720);
    DrawFeature(view, depth, CirclePoints(c, segments), circle_colour, false, options, image);
  }

  RgbImage out{options.width_px, options.height_px, {}};
  cv::Mat rgb;
  cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  out.rgb.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
  return out;
}

void WritePng(const RgbImage& image, const std::filesystem::path& file) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    throw std::invalid_argument(file.string() + ": image size and pixel buffer disagree");
  }
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png))
    throw std::runtime_error(file.string() + ": cannot encode PNG");
  WriteFileAtomically(file, std::string(png.begin(), png.end()));
}

}  // namespace palletlab::cad
