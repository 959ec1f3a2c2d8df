// SVG and JSON written then read give the same sketch: nodes within 0.01 px
// (SVG) or exactly (JSON), and every label.
#include <gtest/gtest.h>

#include <random>

#include "mannequin/core/error.h"
#include "mannequin/sketch/sketch_file.h"
#include "mannequin/sketch/sketch_json.h"
#include "mannequin/sketch/svg.h"

namespace mannequin::sketch {
namespace {

// Strokes with every kind of label, at awkward coordinates.
Sketch randomLabelledSketch(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coordinate(-50.0, 1050.0), unit(0.0, 1.0);
  Sketch sketch;
  sketch.width = 1000.5;
  sketch.height = 750.25;
  for (int s = 0; s < 40; ++s) {
    Stroke stroke;
    const int n = 1 + static_cast<int>(rng() % 30);
    double t = unit(rng);
    for (int i = 0; i < n; ++i) {
      stroke.points.emplace_back(coordinate(rng), coordinate(rng));
      if (s % 3 == 0) stroke.pressure.push_back(std::round(unit(rng) * 1e4) / 1e4);
      if (s % 3 == 0) stroke.time.push_back(std::round((t += 0.016) * 1e4) / 1e4);
      if (s % 2 == 0) stroke.visible.push_back(rng() % 4 != 0);
    }
    if (s % 5 != 4) stroke.part = static_cast<body::BodyPart>(rng() % body::kBodyPartCount);
    stroke.line_type = static_cast<LineType>(rng() % kLineTypeCount);
    if (stroke.line_type == LineType::kJoint) stroke.joint = static_cast<int>(rng() % 24);
    stroke.width = 0.5 + std::round(unit(rng) * 40) / 10;
    sketch.strokes.push_back(std::move(stroke));
  }
  return sketch;
}

void expectSameSketch(const Sketch& a, const Sketch& b, double tolerance) {
  EXPECT_NEAR(a.width, b.width, 1e-6);
  EXPECT_NEAR(a.height, b.height, 1e-6);
  ASSERT_EQ(a.strokes.size(), b.strokes.size());
  for (size_t s = 0; s < a.strokes.size(); ++s) {
    const Stroke& x = a.strokes[s];
    const Stroke& y = b.strokes[s];
    ASSERT_EQ(x.points.size(), y.points.size()) << "stroke " << s;
    for (size_t i = 0; i < x.points.size(); ++i) {
      EXPECT_LE((x.points[i] - y.points[i]).cwiseAbs().maxCoeff(), tolerance) << "stroke " << s;
    }
    // All-visible flags may come back as "no flags"; compare per node.
    for (int i = 0; i < x.size(); ++i) EXPECT_EQ(x.nodeVisible(i), y.nodeVisible(i));
    EXPECT_EQ(x.part, y.part);
    EXPECT_EQ(x.line_type, y.line_type);
    EXPECT_EQ(x.joint, y.joint);
    EXPECT_NEAR(x.width, y.width, 1e-4);
    ASSERT_EQ(x.pressure.size(), y.pressure.size());
    for (size_t i = 0; i < x.pressure.size(); ++i) EXPECT_NEAR(x.pressure[i], y.pressure[i], 1e-4);
    ASSERT_EQ(x.time.size(), y.time.size());
    for (size_t i = 0; i < x.time.size(); ++i) EXPECT_NEAR(x.time[i], y.time[i], 1e-4);
  }
}

TEST(SvgRoundTrip, WrittenThenReadIsTheSameWithin001Px) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Sketch sketch = randomLabelledSketch(seed);
    const std::string svg = writeSvg(sketch);
    expectSameSketch(sketch, readSvg(svg), 0.01);
    // Coarser output is still within half a unit of its last decimal.
    SvgWriteOptions coarse;
    coarse.decimals = 2;
    expectSameSketch(sketch, readSvg(writeSvg(sketch, coarse)), 0.005 + 1e-9);
  }
}

TEST(SvgRoundTrip, OutputIsPlainPathsWithoutBackground) {
  const Sketch sketch = randomLabelledSketch(7);
  const std::string svg = writeSvg(sketch);
  EXPECT_EQ(svg.find("<rect"), std::string::npos);
  size_t paths = 0;
  for (size_t at = svg.find("<path"); at != std::string::npos; at = svg.find("<path", at + 1))
    ++paths;
  EXPECT_EQ(paths, sketch.strokes.size());
  EXPECT_NE(svg.find("fill=\"none\""), std::string::npos);
}

TEST(SvgRoundTrip, SingleNodeStrokeSurvives) {
  Sketch sketch;
  sketch.width = sketch.height = 10;
  Stroke dot;
  dot.points = {Eigen::Vector2d(3, 4)};
  sketch.strokes = {dot};
  expectSameSketch(sketch, readSvg(writeSvg(sketch)), 1e-9);
}

TEST(JsonRoundTrip, WrittenThenReadIsExact) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Sketch sketch = randomLabelledSketch(seed);
    expectSameSketch(sketch, readSketchJson(writeSketchJson(sketch)), 0.0);
    expectSameSketch(sketch, sketchFromJson(sketchToJson(sketch)), 0.0);
  }
}

TEST(JsonRoundTrip, MinimalFormAndIgnoredKeys) {
  const Sketch s = readSketchJson(R"({"width": 640, "height": 480, "pose": {"format": "x"},
      "strokes": [{"points": [[1, 2], [3.5, 4]], "occlusion": 0.3},
                  {"points": [[0, 0]], "visible": [0], "part": "unknown", "line_type": null}]})");
  EXPECT_EQ(s.width, 640);
  ASSERT_EQ(s.strokes.size(), 2u);
  EXPECT_EQ(s.strokes[0].points[1], Eigen::Vector2d(3.5, 4));
  EXPECT_EQ(s.strokes[0].width, kDefaultStrokeWidth);
  EXPECT_FALSE(s.strokes[1].nodeVisible(0));
  EXPECT_FALSE(s.strokes[1].part.has_value());
  // Defaults are not written.
  const nlohmann::json j = sketchToJson(s);
  EXPECT_FALSE(j["strokes"][0].contains("pressure"));
  EXPECT_FALSE(j["strokes"][0].contains("visible"));
  EXPECT_TRUE(j["strokes"][1].contains("visible"));
}

TEST(SketchFile, EitherFormatByContentAndExtension) {
  const Sketch sketch = randomLabelledSketch(3);
  const std::filesystem::path dir = MANNEQUIN_BINARY_DIR "/tests/sketch_file_test";
  std::filesystem::create_directories(dir);
  writeSketchFile(dir / "a.svg", sketch);
  writeSketchFile(dir / "a.json", sketch);
  expectSameSketch(sketch, readSketchFile(dir / "a.svg"), 0.01);
  expectSameSketch(sketch, readSketchFile(dir / "a.json"), 0.0);
  EXPECT_THROW(writeSketchFile(dir / "a.png", sketch), InputError);
  try {
    readSketchFile(dir / "missing.svg");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.svg"), std::string::npos);
  }
}

}  // namespace
}  // namespace mannequin::sketch
