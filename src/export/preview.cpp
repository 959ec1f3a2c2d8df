#include "mannequin/export/preview.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdint>

#include <cairo.h>

#include "mannequin/core/png.h"

namespace mannequin::exporter {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// World -> camera rotation for a view: camera x right, y up, z toward the viewer.
Eigen::Matrix3d viewRotation(const PreviewView& v) {
  const Eigen::Matrix3d camera_to_world =
      (Eigen::AngleAxisd(v.azimuth_deg * kDeg, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(-v.elevation_deg * kDeg, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return camera_to_world.transpose();
}

// Draws the mesh into the rectangle (x0, y0, w, h) of the cairo context.
void drawMannequin(cairo_t* cr, const body::Mesh& mesh, const PreviewView& view, double x0, double y0,
                   double w, double h, bool floor) {
  const Eigen::Matrix3d R = viewRotation(view);
  const Eigen::MatrixX3d cam = mesh.vertices * R.transpose();  // V x 3, camera frame
  // Fit: a fixed scale for a 2.3 m tall frame keeps all poses comparable; centre on the figure.
  const double scale = std::min(w, h) / 2.4 * (h > w ? w / h * 1.25 : 1.0);
  const double cx = 0.5 * (cam.col(0).minCoeff() + cam.col(0).maxCoeff());
  const double cy = 0.5 * (cam.col(1).minCoeff() + cam.col(1).maxCoeff());
  auto toPixel = [&](const Eigen::Vector3d& c) {
    return Eigen::Vector2d(x0 + w / 2 + (c.x() - cx) * scale, y0 + h / 2 - (c.y() - cy) * scale);
  };
  if (floor) {
    cairo_set_source_rgba(cr, 0.55, 0.58, 0.62, 0.5);
    cairo_set_line_width(cr, 1.0);
    for (int i = -4; i <= 4; ++i) {
      for (int axis = 0; axis < 2; ++axis) {
        const double s = 0.25 * i;
        Eigen::Vector3d a = axis ? Eigen::Vector3d(s, 0, -1) : Eigen::Vector3d(-1, 0, s);
        Eigen::Vector3d b = axis ? Eigen::Vector3d(s, 0, 1) : Eigen::Vector3d(1, 0, s);
        const Eigen::Vector2d pa = toPixel(R * a), pb = toPixel(R * b);
        cairo_move_to(cr, pa.x(), pa.y());
        cairo_line_to(cr, pb.x(), pb.y());
      }
    }
    cairo_stroke(cr);
  }
  // Z-buffered rasterisation at 2x2 supersampling into a local buffer,
  // then composited over the cell (painter's order fails on long triangles).
  const int W = static_cast<int>(w) * 2, Hh = static_cast<int>(h) * 2;
  std::vector<float> zbuf(size_t(W) * Hh, -1e30f);
  std::vector<Eigen::Vector3f> colour(size_t(W) * Hh);
  const Eigen::Vector3d light = Eigen::Vector3d(-0.4, 0.7, 0.6).normalized();  // camera frame
  const Eigen::Vector3d wood(0.86, 0.66, 0.45);
  for (int t = 0; t < static_cast<int>(mesh.triangles.rows()); ++t) {
    Eigen::Vector3d c[3], n[3];
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles(t, k);
      c[k] = cam.row(v).transpose();
      n[k] = R * mesh.normals.row(v).transpose();
      p[k] = 2.0 * (toPixel(c[k]) - Eigen::Vector2d(x0, y0));
    }
    const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (std::abs(area) < 1e-12) continue;
    const int xmin = std::max(0, int(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int xmax = std::min(W - 1, int(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int ymin = std::max(0, int(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int ymax = std::min(Hh - 1, int(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int y = ymin; y <= ymax; ++y) {
      for (int x = xmin; x <= xmax; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        auto edge = [&](int a, int b) {
          return ((p[b] - p[a]).x() * (q - p[a]).y() - (p[b] - p[a]).y() * (q - p[a]).x()) / area;
        };
        const double b0 = edge(1, 2), b1 = edge(2, 0), b2 = edge(0, 1);
        if (b0 < 0 || b1 < 0 || b2 < 0) continue;
        const double z = b0 * c[0].z() + b1 * c[1].z() + b2 * c[2].z();
        float& zb = zbuf[size_t(y) * W + x];
        if (z <= zb) continue;
        zb = float(z);
        Eigen::Vector3d normal = (b0 * n[0] + b1 * n[1] + b2 * n[2]).normalized();
        if (normal.z() < 0) normal = -normal;
        const double shade = 0.30 + 0.60 * std::max(0.0, normal.dot(light)) + 0.10 * normal.z();
        colour[size_t(y) * W + x] = (wood * shade).cast<float>();
      }
    }
  }
  cairo_surface_t* layer = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W / 2, Hh / 2);
  cairo_surface_flush(layer);
  unsigned char* data = cairo_image_surface_get_data(layer);
  const int stride = cairo_image_surface_get_stride(layer);
  for (int y = 0; y < Hh / 2; ++y) {
    for (int x = 0; x < W / 2; ++x) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      int covered = 0;
      for (int s = 0; s < 4; ++s) {
        const size_t i = size_t(2 * y + s / 2) * W + (2 * x + s % 2);
        if (zbuf[i] > -1e29f) sum += colour[i], ++covered;
      }
      // Premultiplied ARGB: colour sums already weight by coverage.
      auto* px = reinterpret_cast<uint32_t*>(data + y * stride) + x;
      auto byte = [](float v) { return uint32_t(std::clamp(v / 4.0f, 0.0f, 1.0f) * 255.0f + 0.5f); };
      *px = (uint32_t(covered * 255 / 4) << 24) | (byte(sum.x()) << 16) | (byte(sum.y()) << 8) | byte(sum.z());
    }
  }
  cairo_surface_mark_dirty(layer);
  cairo_set_source_surface(cr, layer, x0, y0);
  cairo_paint(cr);
  cairo_surface_destroy(layer);
}

void caption(cairo_t* cr, const std::string& text, double x, double y, double size) {
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.2);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
}

}  // namespace

void writePosePreview(const std::string& path, const body::Pose& pose, const body::BodyShape& shape,
                      const PreviewOptions& options) {
  const body::Mesh mesh =
      body::posedMesh(body::buildPrimitiveBody(shape), body::Skeleton::fromShape(shape), pose);
  const int n = static_cast<int>(options.views.size());
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, options.cell_width * n, options.cell_height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 0.96, 0.96, 0.97);
  cairo_paint(cr);
  for (int i = 0; i < n; ++i) {
    drawMannequin(cr, mesh, options.views[i], i * options.cell_width, 0, options.cell_width,
                  options.cell_height, options.floor);
  }
  if (!options.caption.empty()) caption(cr, options.caption, 8, 18, 14);
  cairo_destroy(cr);
  writePngAndDestroy(surface, path);
}

void writeContactSheet(const std::string& path, const std::vector<SheetItem>& items,
                       const body::BodyShape& shape, int columns, PreviewView view, int cell_width,
                       int cell_height) {
  const body::PrimitiveBody primitives = body::buildPrimitiveBody(shape);
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);
  const int n = static_cast<int>(items.size());
  columns = std::max(1, std::min(columns, std::max(1, n)));
  const int rows = (n + columns - 1) / columns;
  cairo_surface_t* surface =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, cell_width * columns, cell_height * std::max(1, rows));
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 0.96, 0.96, 0.97);
  cairo_paint(cr);
  for (int i = 0; i < n; ++i) {
    const double x = (i % columns) * cell_width, y = (i / columns) * cell_height;
    const body::Mesh mesh = body::posedMesh(primitives, skeleton, items[i].pose, body::MeshOptions{14, 8});
    drawMannequin(cr, mesh, view, x, y + 10, cell_width, cell_height - 10, true);
    caption(cr, items[i].caption, x + 6, y + 16, 12);
  }
  cairo_destroy(cr);
  writePngAndDestroy(surface, path);
}

}  // namespace mannequin::exporter
