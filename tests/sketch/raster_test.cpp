// The normalised raster: the same drawing at any scale and position gives
// the same image; ink lies where the strokes are and nowhere else; the
// transform maps predictions back to the input's coordinates.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mannequin/core/error.h"
#include "mannequin/sketch/raster.h"

namespace mannequin::sketch {
namespace {

Eigen::Vector2d V(double x, double y) {
  return Eigen::Vector2d(x, y);
}

Stroke polyline(std::vector<Eigen::Vector2d> points) {
  Stroke s;
  s.points = std::move(points);
  return s;
}

Stroke circle(const Eigen::Vector2d& centre, double r, int n = 48) {
  Stroke s;
  for (int k = 0; k <= n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    s.points.push_back(centre + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return s;
}

// A small cylinder-person: head, torso, arms, legs. Pixels, about 100 x 200.
Sketch figure() {
  Sketch s;
  s.width = 300;
  s.height = 300;
  s.strokes.push_back(circle({150, 40}, 15));
  s.strokes.push_back(polyline({{150, 55}, {150, 140}}));
  s.strokes.push_back(polyline({{110, 80}, {150, 70}, {190, 80}, {200, 120}}));
  s.strokes.push_back(polyline({{150, 140}, {130, 190}, {125, 240}}));
  s.strokes.push_back(polyline({{150, 140}, {170, 190}, {180, 240}}));
  return s;
}

Sketch transformed(const Sketch& sketch, double scale, const Eigen::Vector2d& shift) {
  Sketch out = sketch;
  out.width *= scale;
  out.height *= scale;
  for (Stroke& stroke : out.strokes) {
    for (Eigen::Vector2d& p : stroke.points) p = scale * p + shift;
    stroke.width *= scale;
  }
  return out;
}

double maxDifference(const RasterImage& a, const RasterImage& b) {
  double worst = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    worst = std::max(worst, double(std::abs(a.pixels[i] - b.pixels[i])));
  return worst;
}

double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t =
      ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

TEST(Raster, InvariantToScaleAndTranslation) {
  for (const Antialias antialias : {Antialias::kFast, Antialias::kExact}) {
    RasterOptions options;
    options.size = 128;
    options.antialias = antialias;
    Rasterizer rasterizer(options);
    RasterImage reference, other;
    rasterizer.rasterize(figure(), reference);
    for (const auto& [scale, shift] : std::vector<std::pair<double, Eigen::Vector2d>>{
             {0.1, {3, 7}}, {10.0, {-500, 1200}}, {1.0, {250, -40}}, {0.01, {0.5, 0.25}}}) {
      rasterizer.rasterize(transformed(figure(), scale, shift), other);
      EXPECT_LT(maxDifference(reference, other), 0.01) << "scale " << scale;
    }
  }
}

TEST(Raster, InkWhereStrokesAreAndNoneElsewhere) {
  RasterOptions options;
  options.size = 160;
  options.line_width = 1.5;
  Rasterizer rasterizer(options);
  const Sketch sketch = figure();
  RasterImage image;
  const SimilarityTransform t = rasterizer.rasterize(sketch, image);
  ASSERT_EQ(image.width, 160);
  ASSERT_EQ(image.height, 160);
  ASSERT_EQ(image.pixels.size(), 160u * 160u);
  int inked_near = 0, near = 0;
  for (int row = 0; row < image.height; ++row) {
    for (int col = 0; col < image.width; ++col) {
      const Eigen::Vector2d centre(col + 0.5, row + 0.5);
      double d = 1e9;
      for (const Stroke& stroke : sketch.strokes) {
        for (int i = 0; i + 1 < stroke.size(); ++i) {
          d = std::min(d, distanceToSegment(centre, t.apply(stroke.points[i]),
                                            t.apply(stroke.points[i + 1])));
        }
      }
      const float v = image.at(row, col);
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
      if (d > 0.75 + 1.5) {  // beyond half a line and a pixel
        EXPECT_EQ(v, 0.0f) << row << "," << col;
      }
      if (d < 0.3) {
        ++near;
        inked_near += v > 0.5f;
      }
    }
  }
  ASSERT_GT(near, 100);
  EXPECT_EQ(inked_near, near);
}

TEST(Raster, KeepsAspectWithTheMarginAndCentres) {
  RasterOptions options;
  options.size = 128;
  options.margin = 0.1;
  // A wide box 400 x 100 at an offset.
  Sketch s;
  s.width = s.height = 1000;
  s.strokes.push_back(polyline({{300, 500}, {700, 500}, {700, 600}, {300, 600}, {300, 500}}));
  const SimilarityTransform t = normalizationTransform(s, options);
  EXPECT_NEAR(t.scale, 128 * 0.8 / 400, 1e-12);
  EXPECT_NEAR((t.apply(V(300, 500)) - Eigen::Vector2d(12.8, 64 - 12.8)).norm(), 0, 1e-9);
  EXPECT_NEAR((t.apply(V(700, 600)) - Eigen::Vector2d(128 - 12.8, 64 + 12.8)).norm(), 0, 1e-9);
  // Inverse maps raster predictions back to sketch pixels.
  const Eigen::Vector2d q(17.25, 99.5);
  EXPECT_NEAR((t.apply(t.applyInverse(q)) - q).norm(), 0, 1e-12);
  EXPECT_NEAR((t.inverse().apply(q) - t.applyInverse(q)).norm(), 0, 1e-12);
  Eigen::MatrixX2d joints(3, 2);
  joints << 1, 2, 3, 4, 64, 64;
  EXPECT_LT((t.applyInverse(t.apply(joints)) - joints).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR((t.applyInverse(Eigen::Vector2d(64, 64)) - Eigen::Vector2d(500, 550)).norm(), 0,
              1e-9);
}

TEST(Raster, HiddenNodesAreNotDrawnNorCropped) {
  Sketch s;
  s.width = s.height = 200;
  Stroke line = polyline({{0, 100}, {50, 100}, {100, 100}, {150, 100}, {200, 100}});
  line.visible = {true, true, false, true, true};
  s.strokes.push_back(line);
  Stroke hidden = polyline({{100, 0}, {100, 200}});
  hidden.visible = {false, false};
  s.strokes.push_back(hidden);
  RasterOptions options;
  Rasterizer rasterizer(options);
  RasterImage image;
  const SimilarityTransform t = rasterizer.rasterize(s, image);
  // The box is of visible nodes only: the hidden vertical stroke does not widen it.
  EXPECT_NEAR(t.scale, 128 * (1 - 2 * 0.08) / 200, 1e-12);
  const Eigen::Vector2d centre = t.apply(V(100, 100)), quarter = t.apply(V(25, 100));
  EXPECT_EQ(image.at(int(centre.y()), int(centre.x())), 0.0f);  // segments at the hidden node
  EXPECT_GT(image.at(int(quarter.y()), int(quarter.x())), 0.5f);
  const Eigen::Vector2d top = t.apply(V(100, 20));
  EXPECT_EQ(image.at(int(top.y()), int(top.x())), 0.0f);
}

TEST(Raster, DegenerateSketches) {
  RasterOptions options;
  Rasterizer rasterizer(options);
  RasterImage image;
  Sketch dot;
  dot.width = dot.height = 10;
  dot.strokes.push_back(polyline({{3, 4}}));
  dot.strokes.push_back(polyline({{3, 4}, {3, 4}, {3, 4}}));
  const SimilarityTransform t = rasterizer.rasterize(dot, image);
  EXPECT_EQ(t.scale, 1.0);
  EXPECT_NEAR((t.apply(V(3, 4)) - Eigen::Vector2d(64, 64)).norm(), 0, 1e-12);
  EXPECT_GT(image.at(63, 63) + image.at(64, 64), 0.5f);  // a round dot at the centre
  double total = 0;
  for (float v : image.pixels) total += v;
  EXPECT_LT(total, 6.0);  // about pi * 0.75^2 pixels of ink

  // A vertical line: scaled by its height.
  Sketch line;
  line.width = line.height = 10;
  line.strokes.push_back(polyline({{5, 0}, {5, 10}}));
  EXPECT_NEAR(normalizationTransform(line, options).scale, 128 * 0.84 / 10, 1e-12);

  Sketch empty;
  empty.width = empty.height = 10;
  try {
    rasterizer.rasterize(empty, image);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "the sketch has no strokes");
  }
  Sketch hidden = line;
  hidden.strokes[0].visible = {false, false};
  EXPECT_THROW(rasterizer.rasterize(hidden, image), InputError);
  Sketch bad = line;
  bad.strokes[0].points[0].x() = std::nan("");
  EXPECT_THROW(rasterizer.rasterize(bad, image), InputError);
  bad = line;
  bad.strokes[0].visible = {true};
  EXPECT_THROW(rasterizer.rasterize(bad, image), InputError);
}

TEST(Raster, ReuseLeavesNoTraceAndMatchesTheOneOffForm) {
  RasterOptions options;
  options.size = 96;
  Rasterizer rasterizer(options);
  RasterImage first, second;
  rasterizer.rasterize(figure(), first);
  Sketch other;
  other.width = other.height = 10;
  other.strokes.push_back(polyline({{0, 0}, {10, 10}}));
  rasterizer.rasterize(other, second);
  const RasterImage fresh = rasterizeSketch(other, options);
  EXPECT_EQ(maxDifference(second, fresh), 0.0);
  std::vector<float> buffer(96 * 96);
  rasterizer.rasterize(figure(), std::span<float>(buffer));
  EXPECT_TRUE(std::equal(buffer.begin(), buffer.end(), first.pixels.begin()));
}

TEST(Raster, NormalizedSketchAgreesWithTheTransform) {
  RasterOptions options;
  SimilarityTransform t;
  const Sketch n = normalizedSketch(figure(), options, &t);
  EXPECT_EQ(n.width, options.size);
  const Eigen::AlignedBox2d box = boundingBox(n);
  EXPECT_NEAR(box.sizes().maxCoeff(), options.size * (1 - 2 * options.margin), 1e-9);
  EXPECT_NEAR((box.center() - Eigen::Vector2d::Constant(options.size / 2.0)).norm(), 0, 1e-9);
  EXPECT_NEAR((n.strokes[1].points[0] - t.apply(figure().strokes[1].points[0])).norm(), 0, 1e-12);
}

TEST(Raster, OptionsAreChecked) {
  RasterOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.size = 2;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THROW(Rasterizer{options}, InputError);
  options.size = 128;
  options.margin = 0.6;
  EXPECT_FALSE(options.IsValid(&why));
}

TEST(Raster, WritesAPng) {
  const RasterImage image = rasterizeSketch(figure());
  const std::filesystem::path path = MANNEQUIN_BINARY_DIR "/tests/sketch_raster_test.png";
  writeRasterPng(path, image);
  EXPECT_GT(std::filesystem::file_size(path), 100u);
}

}  // namespace
}  // namespace mannequin::sketch
