// Properties of the SVG reader: each path command against hand-computed
// nodes, arcs on their circles, shapes, transforms composed down the tree,
// the canvas, and SVG's stroke semantics (default none, inheritance).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "mannequin/core/error.h"
#include "mannequin/sketch/svg.h"

namespace mannequin::sketch {
namespace {

using Points = std::vector<Eigen::Vector2d>;

// A 100 x 100 document around `content`, stroked black by default.
Sketch readBody(const std::string& content, const std::string& root_attributes = "") {
  return readSvg("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"100\" " +
                 root_attributes + ">" + content + "</svg>");
}

// The nodes of the single stroke drawn by path data `d`.
Points pathNodes(const std::string& d) {
  const Sketch s = readBody("<path stroke=\"black\" d=\"" + d + "\"/>");
  EXPECT_EQ(s.strokes.size(), 1u) << d;
  return s.strokes.empty() ? Points() : s.strokes[0].points;
}

void expectNodes(const Points& actual, const Points& expected, double tolerance = 1e-9) {
  ASSERT_EQ(actual.size(), expected.size());
  for (size_t i = 0; i < actual.size(); ++i) {
    EXPECT_NEAR((actual[i] - expected[i]).norm(), 0.0, tolerance)
        << "node " << i << ": (" << actual[i].transpose() << ") vs (" << expected[i].transpose()
        << ")";
  }
}

Eigen::Vector2d P(double x, double y) {
  return Eigen::Vector2d(x, y);
}

TEST(SvgPath, MoveAndLineAbsoluteAndRelative) {
  expectNodes(pathNodes("M 10 20 L 30 40"), {P(10, 20), P(30, 40)});
  expectNodes(pathNodes("m 10 20 l 5 5"), {P(10, 20), P(15, 25)});
  expectNodes(pathNodes("M10,20L30,40,50,60"), {P(10, 20), P(30, 40), P(50, 60)});
}

TEST(SvgPath, ImplicitRepeatedCommands) {
  // Pairs after a moveto are linetos (relative after m).
  expectNodes(pathNodes("M 0 0 10 10 20 0"), {P(0, 0), P(10, 10), P(20, 0)});
  expectNodes(pathNodes("m 1 1 2 2 3 3"), {P(1, 1), P(3, 3), P(6, 6)});
  expectNodes(pathNodes("M0 0 h 1 2 3"), {P(0, 0), P(1, 0), P(3, 0), P(6, 0)});
}

TEST(SvgPath, CompactNumbers) {
  expectNodes(pathNodes("M1.5.5L-1-2"), {P(1.5, 0.5), P(-1, -2)});
  expectNodes(pathNodes("M1e-3 2E1l+1e1-.5"), {P(0.001, 20), P(10.001, 19.5)});
  expectNodes(pathNodes("M 0.5e1,.5e+1 L 1.,2."), {P(5, 5), P(1, 2)});
}

TEST(SvgPath, HorizontalAndVertical) {
  expectNodes(pathNodes("M 1 2 H 5 V 7 h -2 v -3"), {P(1, 2), P(5, 2), P(5, 7), P(3, 7), P(3, 4)});
}

TEST(SvgPath, ClosePathRepeatsTheFirstNode) {
  expectNodes(pathNodes("M 0 0 L 10 0 L 10 10 Z"), {P(0, 0), P(10, 0), P(10, 10), P(0, 0)});
  expectNodes(pathNodes("M 0 0 L 10 0 L 10 10 L 0 0 z"), {P(0, 0), P(10, 0), P(10, 10), P(0, 0)});
}

TEST(SvgPath, EachSubpathIsOneStroke) {
  const Sketch s =
      readBody("<path stroke=\"black\" d=\"M0 0 L1 1 M 5 5 L 6 6 m 1 1 l 1 0 M 50 50\"/>");
  ASSERT_EQ(s.strokes.size(), 3u);  // the lone moveto at the end draws nothing
  expectNodes(s.strokes[1].points, {P(5, 5), P(6, 6)});
  expectNodes(s.strokes[2].points, {P(7, 7), P(8, 7)});
  // After Z the next subpath starts where the closed one started.
  const Sketch t = readBody("<path stroke=\"black\" d=\"M 0 0 L 10 0 Z l 0 10\"/>");
  ASSERT_EQ(t.strokes.size(), 2u);
  expectNodes(t.strokes[0].points, {P(0, 0), P(10, 0), P(0, 0)});
  expectNodes(t.strokes[1].points, {P(0, 0), P(0, 10)});
}

// Largest distance of polyline nodes from a parametric curve t in [0, 1]:
// the nearest sample, refined by ternary search.
template <typename Curve>
double maxDistanceToCurve(const Points& nodes, Curve curve) {
  double worst = 0;
  for (const Eigen::Vector2d& p : nodes) {
    constexpr int kSamples = 2000;
    int best = 0;
    for (int k = 1; k <= kSamples; ++k) {
      if ((curve(double(k) / kSamples) - p).norm() < (curve(double(best) / kSamples) - p).norm())
        best = k;
    }
    double lo = std::max(0.0, (best - 1.0) / kSamples), hi = std::min(1.0, (best + 1.0) / kSamples);
    for (int i = 0; i < 100; ++i) {
      const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
      if ((curve(a) - p).norm() < (curve(b) - p).norm()) {
        hi = b;
      } else {
        lo = a;
      }
    }
    worst = std::max(worst, (curve(0.5 * (lo + hi)) - p).norm());
  }
  return worst;
}

Eigen::Vector2d cubic(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                      const Eigen::Vector2d& d, double t) {
  const double u = 1 - t;
  return u * u * u * a + 3 * u * u * t * b + 3 * u * t * t * c + t * t * t * d;
}

TEST(SvgPath, CubicEndpointsExactAndNodesOnTheCurve) {
  const Points nodes = pathNodes("M 0 0 C 0 40 40 40 40 0");
  ASSERT_GE(nodes.size(), 5u);
  EXPECT_EQ(nodes.front(), P(0, 0));
  EXPECT_EQ(nodes.back(), P(40, 0));
  EXPECT_LT(maxDistanceToCurve(
                nodes, [](double t) { return cubic(P(0, 0), P(0, 40), P(40, 40), P(40, 0), t); }),
            1e-6);
  // Chords stay within the flattening tolerance: chord midpoints near the curve.
  Points midpoints;
  for (size_t i = 0; i + 1 < nodes.size(); ++i)
    midpoints.push_back(0.5 * (nodes[i] + nodes[i + 1]));
  EXPECT_LT(
      maxDistanceToCurve(midpoints,
                         [](double t) { return cubic(P(0, 0), P(0, 40), P(40, 40), P(40, 0), t); }),
      0.25);
  // Relative form, moved by the current point.
  const Points relative = pathNodes("M 5 5 c 0 40 40 40 40 0");
  ASSERT_EQ(relative.size(), nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i)
    EXPECT_NEAR((relative[i] - nodes[i] - P(5, 5)).norm(), 0, 1e-9);
}

TEST(SvgPath, SmoothCubicReflectsTheLastControlPoint) {
  expectNodes(pathNodes("M 0 0 C 0 10 10 10 10 0 S 20 -10 20 0"),
              pathNodes("M 0 0 C 0 10 10 10 10 0 C 10 -10 20 -10 20 0"));
  expectNodes(pathNodes("M 0 0 C 0 10 10 10 10 0 s 10 -10 10 0"),
              pathNodes("M 0 0 C 0 10 10 10 10 0 C 10 -10 20 -10 20 0"));
  // Without a preceding cubic the first control point is the current point.
  expectNodes(pathNodes("M 0 0 S 10 10 20 0"), pathNodes("M 0 0 C 0 0 10 10 20 0"));
}

TEST(SvgPath, QuadraticAndSmoothQuadratic) {
  const Points q = pathNodes("M 0 0 Q 20 20 40 0");
  EXPECT_EQ(q.front(), P(0, 0));
  EXPECT_EQ(q.back(), P(40, 0));
  EXPECT_LT(maxDistanceToCurve(q, [](double t) { return P(40 * t, 40 * t * (1 - t)); }), 1e-6);
  expectNodes(pathNodes("M 0 0 Q 10 10 20 0 T 40 0"),
              pathNodes("M 0 0 Q 10 10 20 0 Q 30 -10 40 0"));
  expectNodes(pathNodes("M 0 0 q 10 10 20 0 t 20 0"),
              pathNodes("M 0 0 Q 10 10 20 0 Q 30 -10 40 0"));
  // Without a preceding quadratic the control point is the current point: a line.
  const Points line = pathNodes("M 0 0 T 20 0");
  EXPECT_EQ(line.front(), P(0, 0));
  EXPECT_EQ(line.back(), P(20, 0));
  for (const auto& p : line) EXPECT_EQ(p.y(), 0.0);
}

TEST(SvgPath, ArcEndpointsExactAndNodesOnTheCircle) {
  // Semicircle from (0, 50) to (100, 50), centre (50, 50); sweep 1 runs through
  // increasing angle, which (y down) passes the top (50, 0).
  const Points arc = pathNodes("M 0 50 A 50 50 0 0 1 100 50");
  ASSERT_GE(arc.size(), 10u);
  EXPECT_EQ(arc.front(), P(0, 50));
  EXPECT_EQ(arc.back(), P(100, 50));
  double top = 1e9;
  for (const auto& p : arc) {
    EXPECT_NEAR((p - P(50, 50)).norm(), 50.0, 1e-9);
    top = std::min(top, p.y());
  }
  EXPECT_LT(top, 0.5);
  // The chords stay within 0.25 px of the circle.
  for (size_t i = 0; i + 1 < arc.size(); ++i) {
    EXPECT_GT((0.5 * (arc[i] + arc[i + 1]) - P(50, 50)).norm(), 50.0 - 0.25);
  }
  // sweep 0 passes the bottom; the relative form matches.
  const Points below = pathNodes("M 0 50 A 50 50 0 0 0 100 50");
  double bottom = -1e9;
  for (const auto& p : below) bottom = std::max(bottom, p.y());
  EXPECT_GT(bottom, 99.5);
  expectNodes(pathNodes("M 0 50 a 50 50 0 0 1 100 0"), arc, 1e-9);
}

TEST(SvgPath, ArcLargeFlagRadiusScalingAndRotation) {
  // Quarter vs three-quarter arcs of the circle centred (0, 0) or (10, 10).
  const Points small = pathNodes("M 10 0 A 10 10 0 0 1 0 10");
  const Points large = pathNodes("M 10 0 A 10 10 0 1 1 0 10");
  for (const auto& p : small) EXPECT_NEAR(p.norm(), 10.0, 1e-9);
  for (const auto& p : large) EXPECT_NEAR((p - P(10, 10)).norm(), 10.0, 1e-9);
  EXPECT_GT(large.size(), 2 * small.size());
  // Radii too small to reach are scaled up: a semicircle of radius 5.
  for (const auto& p : pathNodes("M 0 0 A 1 1 0 0 1 10 0"))
    EXPECT_NEAR((p - P(5, 0)).norm(), 5.0, 1e-9);
  // Rotated ellipse (rx 20, ry 10, 30 degrees) from its +x vertex to its +y vertex.
  const double phi = 30 * std::numbers::pi / 180, c = std::cos(phi), s = std::sin(phi);
  const Eigen::Vector2d centre(50, 50);
  const Eigen::Vector2d a = centre + 20 * P(c, s), b = centre + 10 * P(-s, c);
  const Points rotated =
      pathNodes("M " + std::to_string(a.x()) + " " + std::to_string(a.y()) + " A 20 10 30 0 1 " +
                std::to_string(b.x()) + " " + std::to_string(b.y()));
  for (const auto& p : rotated) {
    const Eigen::Vector2d d = p - centre;
    const double u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
    EXPECT_NEAR(u * u / 400 + v * v / 100, 1.0, 1e-5);
  }
  // Compact flags: "1110 10" is large 1, sweep 1, then 10 10.
  EXPECT_EQ(pathNodes("M0 0 a10 10 0 1110 10").back(), P(10, 10));
  // A zero radius is a straight line.
  expectNodes(pathNodes("M 0 0 A 0 5 0 0 1 10 0"), {P(0, 0), P(10, 0)});
}

TEST(SvgShapes, LinePolylinePolygonRect) {
  const Sketch s = readBody(
      "<g stroke=\"black\"><line x1=\"1\" y1=\"2\" x2=\"3\" y2=\"4\"/>"
      "<polyline points=\"0,0 10,0 10,10\"/><polygon points=\"0 0 10 0 10 10\"/>"
      "<rect x=\"10\" y=\"20\" width=\"30\" height=\"40\"/></g>");
  ASSERT_EQ(s.strokes.size(), 4u);
  expectNodes(s.strokes[0].points, {P(1, 2), P(3, 4)});
  expectNodes(s.strokes[1].points, {P(0, 0), P(10, 0), P(10, 10)});
  expectNodes(s.strokes[2].points, {P(0, 0), P(10, 0), P(10, 10), P(0, 0)});
  expectNodes(s.strokes[3].points, {P(10, 20), P(40, 20), P(40, 60), P(10, 60), P(10, 20)});
}

TEST(SvgShapes, CircleAndEllipseAreClosedAndOnTheCurve) {
  const Sketch s = readBody(
      "<circle stroke=\"black\" cx=\"50\" cy=\"40\" r=\"20\"/>"
      "<ellipse stroke=\"black\" cx=\"50\" cy=\"40\" rx=\"30\" ry=\"10\"/>");
  ASSERT_EQ(s.strokes.size(), 2u);
  const Points& circle = s.strokes[0].points;
  EXPECT_EQ(circle.front(), P(70, 40));  // starts at angle 0
  EXPECT_EQ(circle.back(), circle.front());
  for (const auto& p : circle) EXPECT_NEAR((p - P(50, 40)).norm(), 20.0, 1e-9);
  for (const auto& p : s.strokes[1].points) {
    EXPECT_NEAR(std::pow((p.x() - 50) / 30, 2) + std::pow((p.y() - 40) / 10, 2), 1.0, 1e-9);
  }
  EXPECT_EQ(s.strokes[1].points.back(), s.strokes[1].points.front());
}

TEST(SvgShapes, RoundedRect) {
  const Sketch s =
      readBody("<rect stroke=\"black\" x=\"10\" y=\"20\" width=\"30\" height=\"40\" rx=\"5\"/>");
  ASSERT_EQ(s.strokes.size(), 1u);
  const Points& r = s.strokes[0].points;
  EXPECT_EQ(r.front(), P(15, 20));
  EXPECT_EQ(r.back(), P(15, 20));
  for (const auto& p : r) {
    EXPECT_GE(p.x(), 10 - 1e-9);
    EXPECT_LE(p.x(), 40 + 1e-9);
    EXPECT_GE(p.y(), 20 - 1e-9);
    EXPECT_LE(p.y(), 60 + 1e-9);
    // ry defaults to rx: the top-left corner is a quarter circle about (15, 25).
    if (p.x() < 15 && p.y() < 25) {
      EXPECT_NEAR((p - P(15, 25)).norm(), 5.0, 1e-9);
    }
    EXPECT_FALSE(p == P(10, 20));  // the sharp corner is cut
  }
}

TEST(SvgTransforms, NestedGroupsCompose) {
  const Sketch s = readBody(
      "<g transform=\"translate(10,20)\"><g transform=\"scale(2)\">"
      "<path stroke=\"black\" stroke-width=\"3\" d=\"M 1 1 L 2 2\"/></g></g>");
  ASSERT_EQ(s.strokes.size(), 1u);
  expectNodes(s.strokes[0].points, {P(12, 22), P(14, 24)});
  EXPECT_NEAR(s.strokes[0].width, 6.0, 1e-12);  // stroke-width scales with the transform
}

TEST(SvgTransforms, EachKindAndLists) {
  auto node = [](const std::string& transform, const std::string& point) {
    const Sketch s = readBody("<path stroke=\"black\" transform=\"" + transform + "\" d=\"M " +
                              point + " L 0 0\"/>");
    return s.strokes.at(0).points.at(0);
  };
  EXPECT_NEAR((node("rotate(90)", "1 0") - P(0, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("rotate(90 10 10)", "11 10") - P(10, 11)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("rotate(90, 10, 10)", "11 10") - P(10, 11)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("matrix(1 2 3 4 5 6)", "1 1") - P(1 + 3 + 5, 2 + 4 + 6)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("skewX(45)", "0 1") - P(1, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("skewY(45)", "1 0") - P(1, 1)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("scale(2 3)", "1 1") - P(2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("translate(10)", "1 1") - P(11, 1)).norm(), 0, 1e-12);
  // A list applies right to left to the point: scale first, then translate.
  EXPECT_NEAR((node("translate(10) scale(2)", "1 1") - P(12, 2)).norm(), 0, 1e-12);
  EXPECT_NEAR((node("scale(2),translate(10)", "1 1") - P(22, 2)).norm(), 0, 1e-12);
}

TEST(SvgTransforms, FlatteningToleranceIsOnTheCanvas) {
  // A radius-10 circle scaled 20x is a radius-200 circle on the canvas: its
  // chords must still be within 0.25 px.
  const Sketch s = readBody("<g transform=\"scale(20)\"><circle stroke=\"black\" r=\"10\"/></g>");
  const Points& c = s.strokes.at(0).points;
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    EXPECT_NEAR(c[i].norm(), 200.0, 1e-9);
    EXPECT_GT((0.5 * (c[i] + c[i + 1])).norm(), 200.0 - 0.25);
  }
}

TEST(SvgCanvas, SizeAndViewBox) {
  Sketch s = readSvg(
      "<svg width=\"200\" height=\"100\" viewBox=\"0 0 100 50\">"
      "<path stroke=\"#000\" d=\"M 10 10 L 20 20\"/></svg>");
  EXPECT_EQ(s.width, 200);
  EXPECT_EQ(s.height, 100);
  expectNodes(s.strokes.at(0).points, {P(20, 20), P(40, 40)});
  // Only a viewBox: the canvas is its size, origin at its corner.
  s = readSvg("<svg viewBox=\"-10 -20 100 50\"><path stroke=\"#000\" d=\"M 0 0 L 10 0\"/></svg>");
  EXPECT_EQ(s.width, 100);
  EXPECT_EQ(s.height, 50);
  expectNodes(s.strokes.at(0).points, {P(10, 20), P(20, 20)});
  // Aspect mismatch: uniform scale, centred (xMidYMid meet).
  s = readSvg(
      "<svg width=\"200\" height=\"200\" viewBox=\"0 0 100 50\">"
      "<path stroke=\"#000\" d=\"M 0 0 L 100 50\"/></svg>");
  expectNodes(s.strokes.at(0).points, {P(0, 50), P(200, 150)});
  s = readSvg(
      "<svg width=\"200\" height=\"200\" viewBox=\"0 0 100 50\" preserveAspectRatio=\"none\">"
      "<path stroke=\"#000\" d=\"M 0 0 L 100 50\"/></svg>");
  expectNodes(s.strokes.at(0).points, {P(0, 0), P(200, 200)});
  // Units.
  s = readSvg("<svg width=\"10mm\" height=\"1in\"><path stroke=\"#000\" d=\"M 0 0 L 1 1\"/></svg>");
  EXPECT_NEAR(s.width, 37.795275590551, 1e-9);
  EXPECT_NEAR(s.height, 96.0, 1e-12);
  // Neither: the strokes' extent from the origin.
  s = readSvg("<svg><path stroke=\"#000\" d=\"M 10 20 L 300 150\"/></svg>");
  EXPECT_EQ(s.width, 300);
  EXPECT_EQ(s.height, 150);
}

TEST(SvgStroke, DefaultIsNoneAndFilledBackgroundIsNotAStroke) {
  const Sketch s = readBody(
      "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>"
      "<path fill=\"black\" d=\"M 0 0 L 10 10 L 0 10 Z\"/>"
      "<path d=\"M 0 0 L 10 10\"/>"
      "<path stroke=\"black\" d=\"M 1 1 L 2 2\"/>");
  ASSERT_EQ(s.strokes.size(), 1u);
  expectNodes(s.strokes[0].points, {P(1, 1), P(2, 2)});
}

TEST(SvgStroke, InheritanceAndCascade) {
  auto count = [](const std::string& content) { return readBody(content).strokes.size(); };
  EXPECT_EQ(count("<g stroke=\"black\"><path d=\"M0 0 L1 1\"/></g>"), 1u);
  EXPECT_EQ(count("<g style=\"stroke:#000\"><g><path d=\"M0 0 L1 1\"/></g></g>"), 1u);
  EXPECT_EQ(count("<g stroke=\"black\"><path stroke=\"none\" d=\"M0 0 L1 1\"/></g>"), 0u);
  EXPECT_EQ(count("<g stroke=\"black\"><path style=\"stroke: none\" d=\"M0 0 L1 1\"/></g>"), 0u);
  // style beats the presentation attribute.
  EXPECT_EQ(count("<path stroke=\"none\" style=\"stroke:red\" d=\"M0 0 L1 1\"/>"), 1u);
  EXPECT_EQ(count("<path stroke=\"black\" stroke-opacity=\"0\" d=\"M0 0 L1 1\"/>"), 0u);
  EXPECT_EQ(count("<path stroke=\"black\" stroke-width=\"0\" d=\"M0 0 L1 1\"/>"), 0u);
  EXPECT_EQ(count("<g display=\"none\"><path stroke=\"black\" d=\"M0 0 L1 1\"/></g>"), 0u);
  EXPECT_EQ(count("<g visibility=\"hidden\"><path stroke=\"black\" d=\"M0 0 L1 1\"/></g>"), 0u);
  EXPECT_EQ(count("<g visibility=\"hidden\"><path visibility=\"visible\" stroke=\"black\" d=\"M0 0 "
                  "L1 1\"/></g>"),
            1u);
  EXPECT_EQ(count("<defs><path id=\"p\" stroke=\"black\" d=\"M0 0 L1 1\"/></defs>"), 0u);
  EXPECT_EQ(count("<g stroke=\"black\"><text>hi</text></g>"), 0u);
  // <style> rules, wherever the sheet is.
  EXPECT_EQ(count("<path class=\"ink\" d=\"M0 0 L1 1\"/><style>.ink { stroke: #000 }</style>"), 1u);
  EXPECT_EQ(count("<style><![CDATA[ path { stroke: black } .bg { stroke: none } ]]></style>"
                  "<path d=\"M0 0 L1 1\"/><path class=\"bg\" d=\"M0 0 L1 1\"/>"),
            1u);
}

TEST(SvgStroke, WidthInheritsAndScales) {
  const Sketch s = readBody(
      "<g stroke=\"black\" stroke-width=\"4\"><path d=\"M0 0 L1 1\"/>"
      "<path transform=\"scale(0.5)\" d=\"M0 0 L1 1\"/><path style=\"stroke-width:3px\" d=\"M0 0 "
      "L1 1\"/></g>"
      "<path stroke=\"black\" d=\"M0 0 L1 1\"/>");
  ASSERT_EQ(s.strokes.size(), 4u);
  EXPECT_DOUBLE_EQ(s.strokes[0].width, 4.0);
  EXPECT_DOUBLE_EQ(s.strokes[1].width, 2.0);
  EXPECT_DOUBLE_EQ(s.strokes[2].width, 3.0);
  EXPECT_DOUBLE_EQ(s.strokes[3].width, 1.0);  // SVG's initial stroke-width
}

TEST(SvgLabels, DataAttributesOnShapesAndGroups) {
  const Sketch s = readBody(
      "<g stroke=\"black\" data-part=\"left_forearm\" data-line-type=\"silhouette\">"
      "<path d=\"M0 0 L1 1 L2 2 L3 3\" data-visible=\"1 1 0 1\"/>"
      "<circle r=\"5\" cx=\"10\" cy=\"10\" data-line-type=\"joint\" data-joint=\"18\"/>"
      "<path data-part=\"unknown\" d=\"M0 0 L1 1\" data-pressure=\"0.25 0.5\" data-t=\"0 "
      "0.016\"/></g>");
  ASSERT_EQ(s.strokes.size(), 3u);
  EXPECT_EQ(s.strokes[0].part, body::BodyPart::kLeftForearm);
  EXPECT_EQ(s.strokes[0].line_type, LineType::kSilhouette);
  EXPECT_EQ(s.strokes[0].visible, (std::vector<bool>{true, true, false, true}));
  EXPECT_EQ(s.strokes[1].part, body::BodyPart::kLeftForearm);
  EXPECT_EQ(s.strokes[1].line_type, LineType::kJoint);
  EXPECT_EQ(s.strokes[1].joint, 18);
  EXPECT_FALSE(s.strokes[2].part.has_value());
  EXPECT_EQ(s.strokes[2].pressure, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(s.strokes[2].time, (std::vector<double>{0.0, 0.016}));
  EXPECT_FALSE(s.strokes[0].joint.has_value());
}

TEST(SvgXml, CommentsCdataEntitiesDoctypeNamespaces) {
  const Sketch s = readSvg(
      "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!DOCTYPE svg PUBLIC \"-//W3C//DTD SVG 1.1//EN\" "
      "\"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd\" [\n"
      "  <!ENTITY ns_svg \"http://www.w3.org/2000/svg\">\n  <!ENTITY ten \"10\">\n]>\n"
      "<!-- a comment with <tags> -->\n"
      "<svg:svg xmlns:svg=\"&ns_svg;\" xmlns:ink=\"http://www.inkscape.org/namespaces/inkscape\" "
      "width='100' height=\"100\">\n"
      "  <ink:path stroke=\"black\" d=\"M 0 0 L 5 5\"/>\n"
      "  <svg:path stroke=\"black\" d=\"M &ten; &#x31;0 L &#50;0 5\" "
      "data-x='&lt;&gt;&quot;&apos;&amp;ten;'/>\n"
      "</svg:svg>\n<!-- trailing -->\n");
  // The Inkscape-namespace element is not SVG; entities expand in attributes.
  ASSERT_EQ(s.strokes.size(), 1u);
  expectNodes(s.strokes[0].points, {P(10, 10), P(20, 5)});
}

TEST(SvgFixtures, DrawingAppExports) {
  const std::string dir = MANNEQUIN_SOURCE_DIR "/tests/sketch/data/";
  // Inkscape-style: a white background rect, layers, style attributes, sodipodi metadata.
  const Sketch inkscape = readSvgFile(dir + "inkscape_figure.svg");
  EXPECT_EQ(inkscape.strokes.size(), 4u);
  EXPECT_NEAR(inkscape.width, 210.0 * 96 / 25.4, 1e-6);
  // Illustrator-style: entities in the DOCTYPE, a <style> sheet with classes.
  const Sketch illustrator = readSvgFile(dir + "illustrator_figure.svg");
  EXPECT_EQ(illustrator.strokes.size(), 3u);
  // Our own labelled output.
  const Sketch labelled = readSvgFile(dir + "labelled_figure.svg");
  ASSERT_EQ(labelled.strokes.size(), 3u);
  EXPECT_EQ(labelled.strokes[0].part, body::BodyPart::kHead);
  EXPECT_EQ(labelled.strokes[2].visible, (std::vector<bool>{true, false, true}));
}

}  // namespace
}  // namespace mannequin::sketch
