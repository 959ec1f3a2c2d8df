#include "svg_geometry.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "mannequin/core/error.h"
#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch::detail {

namespace {

constexpr double kPi = std::numbers::pi;

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
}
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}

std::string excerpt(std::string_view s, std::size_t pos) {
  std::string out(s.substr(pos, 16));
  for (char& c : out) {
    if (isSpace(c)) c = ' ';
  }
  return pos + 16 < s.size() ? out + "..." : out;
}

// Reads the tokens of SVG attribute micro-syntaxes.
class Scanner {
 public:
  Scanner(std::string_view text, std::string_view what) : s_(text), what_(what) {}

  void skipSpace() {
    while (pos_ < s_.size() && isSpace(s_[pos_])) ++pos_;
  }
  // Whitespace, at most one comma, whitespace.
  void skipSeparator() {
    skipSpace();
    if (pos_ < s_.size() && s_[pos_] == ',') {
      ++pos_;
      skipSpace();
    }
  }
  bool atEnd() const { return pos_ >= s_.size(); }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void advance() { ++pos_; }
  std::size_t position() const { return pos_; }
  bool atNumberStart() const {
    const char c = peek();
    return isDigit(c) || c == '.' || c == '-' || c == '+';
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(std::string(what_) + ": " + message + " at character " +
                     std::to_string(pos_ + 1) +
                     (pos_ < s_.size() ? " (\"" + excerpt(s_, pos_) + "\")" : " (the end)"));
  }

  // One number per the SVG grammar: sign? (digits ('.' digits?)? | '.' digits) exponent?
  // "1.5.5" is 1.5 then .5, "-1-2" is -1 then -2.
  double number() {
    const std::size_t start = pos_;
    std::size_t p = pos_;
    if (p < s_.size() && (s_[p] == '+' || s_[p] == '-')) ++p;
    std::size_t digits = 0;
    while (p < s_.size() && isDigit(s_[p])) ++p, ++digits;
    if (p < s_.size() && s_[p] == '.') {
      ++p;
      while (p < s_.size() && isDigit(s_[p])) ++p, ++digits;
    }
    if (digits == 0) fail("expected a number");
    if (p < s_.size() && (s_[p] == 'e' || s_[p] == 'E')) {
      std::size_t q = p + 1;
      if (q < s_.size() && (s_[q] == '+' || s_[q] == '-')) ++q;
      if (q < s_.size() && isDigit(s_[q])) {
        while (q < s_.size() && isDigit(s_[q])) ++q;
        p = q;
      }
    }
    const char* first = s_.data() + start + (s_[start] == '+' ? 1 : 0);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(first, s_.data() + p, value);
    if (ec == std::errc::result_out_of_range || (ec == std::errc() && !std::isfinite(value))) {
      fail("number out of range");
    }
    if (ec != std::errc() || end != s_.data() + p) fail("bad number");
    pos_ = p;
    return value;
  }
  double nextNumber() {
    skipSeparator();
    return number();
  }
  bool nextFlag() {
    skipSeparator();
    const char c = peek();
    if (c != '0' && c != '1') fail("expected an arc flag 0 or 1");
    ++pos_;
    return c == '1';
  }

 private:
  std::string_view s_;
  std::string_view what_;
  std::size_t pos_ = 0;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace

double parseNumber(std::string_view text, std::string_view what) {
  const std::string_view t = trim(text);
  Scanner scanner(t, what);
  const double value = scanner.number();
  if (!scanner.atEnd()) scanner.fail("unexpected text after the number");
  return value;
}

std::vector<double> parseNumberList(std::string_view text, std::string_view what) {
  Scanner scanner(text, what);
  std::vector<double> values;
  scanner.skipSpace();
  while (!scanner.atEnd()) {
    values.push_back(scanner.number());
    scanner.skipSeparator();
  }
  return values;
}

double parseLength(std::string_view text, std::string_view what, double percent_base) {
  const std::string_view t = trim(text);
  Scanner scanner(t, what);
  const double value = scanner.number();
  const std::string_view unit = t.substr(scanner.position());
  if (unit.empty() || unit == "px") return value;
  if (unit == "%") return value / 100.0 * percent_base;
  if (unit == "mm") return value * 96.0 / 25.4;
  if (unit == "cm") return value * 96.0 / 2.54;
  if (unit == "in") return value * 96.0;
  if (unit == "pt") return value * 96.0 / 72.0;
  if (unit == "pc") return value * 16.0;
  throw InputError(std::string(what) + ": unsupported unit \"" + std::string(unit) +
                   "\" (use px, mm, cm, in, pt, pc or %)");
}

Eigen::Affine2d parseTransformList(std::string_view text) {
  Scanner scanner(text, "transform");
  Eigen::Affine2d result = Eigen::Affine2d::Identity();
  for (;;) {
    scanner.skipSeparator();
    if (scanner.atEnd()) break;
    std::string name;
    while (std::isalpha(static_cast<unsigned char>(scanner.peek()))) {
      name += scanner.peek();
      scanner.advance();
    }
    if (name.empty()) scanner.fail("expected a transform name");
    scanner.skipSpace();
    if (scanner.peek() != '(') scanner.fail("expected '(' after " + name);
    scanner.advance();
    std::vector<double> a;
    scanner.skipSpace();
    while (scanner.peek() != ')') {
      if (scanner.atEnd()) scanner.fail("missing ')' after " + name);
      if (a.size() >= 6) scanner.fail("too many numbers in " + name + "(...)");
      a.push_back(a.empty() ? scanner.number() : scanner.nextNumber());
      scanner.skipSpace();
    }
    scanner.advance();
    auto want = [&](std::initializer_list<std::size_t> counts) {
      if (std::find(counts.begin(), counts.end(), a.size()) == counts.end()) {
        scanner.fail(name + "(...) takes " + std::to_string(*counts.begin()) +
                     (counts.size() > 1 ? " or " + std::to_string(*(counts.end() - 1)) : "") +
                     " numbers, not " + std::to_string(a.size()));
      }
    };
    Eigen::Affine2d t = Eigen::Affine2d::Identity();
    constexpr double kDeg = kPi / 180.0;
    if (name == "matrix") {
      want({6});
      t.matrix() << a[0], a[2], a[4], a[1], a[3], a[5], 0, 0, 1;
    } else if (name == "translate") {
      want({1, 2});
      t.translate(Eigen::Vector2d(a[0], a.size() > 1 ? a[1] : 0.0));
    } else if (name == "scale") {
      want({1, 2});
      t.scale(Eigen::Vector2d(a[0], a.size() > 1 ? a[1] : a[0]));
    } else if (name == "rotate") {
      want({1, 3});
      const Eigen::Vector2d centre =
          a.size() == 3 ? Eigen::Vector2d(a[1], a[2]) : Eigen::Vector2d(0, 0);
      t.translate(centre).rotate(a[0] * kDeg).translate(-centre);
    } else if (name == "skewX") {
      want({1});
      t.linear() << 1, std::tan(a[0] * kDeg), 0, 1;
    } else if (name == "skewY") {
      want({1});
      t.linear() << 1, 0, std::tan(a[0] * kDeg), 1;
    } else {
      scanner.fail("unknown transform \"" + name +
                   "\" (use matrix, translate, scale, rotate, skewX, skewY)");
    }
    result = result * t;
  }
  if (!result.matrix().allFinite()) throw InputError("transform: not finite");
  return result;
}

double maxStretch(const Eigen::Affine2d& transform) {
  const Eigen::Matrix2d m = transform.linear().transpose() * transform.linear();
  const double half_trace = 0.5 * (m(0, 0) + m(1, 1));
  const double half_diff = 0.5 * (m(0, 0) - m(1, 1));
  return std::sqrt(half_trace + std::sqrt(half_diff * half_diff + m(0, 1) * m(0, 1)));
}

PathBuilder::PathBuilder(const Eigen::Affine2d& user_to_canvas, const Limits& limits,
                         std::size_t& node_count, std::vector<Subpath>& out)
    : transform_(user_to_canvas), limits_(limits), node_count_(node_count), out_(out) {}

void PathBuilder::addCanvasPoint(const Eigen::Vector2d& q) {
  if (!(std::abs(q.x()) <= kMaxCoordinate && std::abs(q.y()) <= kMaxCoordinate)) {
    throw InputError("a coordinate is not finite or beyond +-1e9 px on the canvas");
  }
  if (++node_count_ > limits_.max_nodes) {
    throw InputError("the drawing has more than " + std::to_string(limits_.max_nodes) +
                     " nodes (the reader's limit)");
  }
  subpath_.points.push_back(q);
}

int PathBuilder::segmentsFor(double estimate) const {
  if (!std::isfinite(estimate) || estimate < 1.0) return 1;
  return static_cast<int>(std::min<double>(std::ceil(estimate), limits_.max_segments_per_curve));
}

void PathBuilder::moveTo(const Eigen::Vector2d& p) {
  finish();
  subpath_.points.clear();
  subpath_.closed = false;
  open_ = true;
  drawn_ = false;
  current_ = start_ = p;
  addCanvasPoint(transform_ * p);
}

void PathBuilder::lineTo(const Eigen::Vector2d& p) {
  if (!open_) moveTo(current_);
  addCanvasPoint(transform_ * p);
  drawn_ = true;
  current_ = p;
}

void PathBuilder::quadraticTo(const Eigen::Vector2d& c, const Eigen::Vector2d& p) {
  if (!open_) moveTo(current_);
  const Eigen::Vector2d q0 = transform_ * current_, q1 = transform_ * c, q2 = transform_ * p;
  // Chord error of n uniform steps <= |B''| / (8 n^2), B'' = 2 (q0 - 2 q1 + q2).
  const double second = 2.0 * (q0 - 2.0 * q1 + q2).norm();
  const int n = segmentsFor(std::sqrt(second / (8.0 * limits_.tolerance)));
  for (int k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) / n, u = 1.0 - t;
    addCanvasPoint(u * u * q0 + 2.0 * u * t * q1 + t * t * q2);
  }
  addCanvasPoint(q2);
  drawn_ = true;
  current_ = p;
}

void PathBuilder::cubicTo(const Eigen::Vector2d& c1, const Eigen::Vector2d& c2,
                          const Eigen::Vector2d& p) {
  if (!open_) moveTo(current_);
  const Eigen::Vector2d q0 = transform_ * current_, q1 = transform_ * c1, q2 = transform_ * c2,
                        q3 = transform_ * p;
  // |B''| <= 6 max(|q0 - 2 q1 + q2|, |q1 - 2 q2 + q3|).
  const double second = 6.0 * std::max((q0 - 2.0 * q1 + q2).norm(), (q1 - 2.0 * q2 + q3).norm());
  const int n = segmentsFor(std::sqrt(second / (8.0 * limits_.tolerance)));
  for (int k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) / n, u = 1.0 - t;
    addCanvasPoint(u * u * u * q0 + 3.0 * u * u * t * q1 + 3.0 * u * t * t * q2 + t * t * t * q3);
  }
  addCanvasPoint(q3);
  drawn_ = true;
  current_ = p;
}

void PathBuilder::arcTo(double rx, double ry, double x_axis_rotation_degrees, bool large_arc,
                        bool sweep, const Eigen::Vector2d& p) {
  if (!open_) moveTo(current_);
  const Eigen::Vector2d p0 = current_;
  if (p0 == p) {  // an arc to its own start draws nothing (F.6.2)
    return;
  }
  rx = std::abs(rx);
  ry = std::abs(ry);
  if (rx == 0.0 || ry == 0.0) {
    lineTo(p);
    return;
  }
  const double phi = x_axis_rotation_degrees * kPi / 180.0;
  const double cos_phi = std::cos(phi), sin_phi = std::sin(phi);
  // F.6.5: the centre parameterisation.
  const Eigen::Vector2d half = 0.5 * (p0 - p);
  const double x1 = cos_phi * half.x() + sin_phi * half.y();
  const double y1 = -sin_phi * half.x() + cos_phi * half.y();
  const double lambda = (x1 * x1) / (rx * rx) + (y1 * y1) / (ry * ry);
  if (lambda > 1.0) {  // F.6.6: radii too small to reach; scale them up
    rx *= std::sqrt(lambda);
    ry *= std::sqrt(lambda);
  }
  const double rx2 = rx * rx, ry2 = ry * ry;
  const double numerator = rx2 * ry2 - rx2 * y1 * y1 - ry2 * x1 * x1;
  const double denominator = rx2 * y1 * y1 + ry2 * x1 * x1;
  double coefficient = denominator > 0.0 ? std::sqrt(std::max(0.0, numerator / denominator)) : 0.0;
  if (large_arc == sweep) coefficient = -coefficient;
  const double cx1 = coefficient * rx * y1 / ry;
  const double cy1 = -coefficient * ry * x1 / rx;
  const Eigen::Vector2d centre(cos_phi * cx1 - sin_phi * cy1 + 0.5 * (p0.x() + p.x()),
                               sin_phi * cx1 + cos_phi * cy1 + 0.5 * (p0.y() + p.y()));
  const Eigen::Vector2d u((x1 - cx1) / rx, (y1 - cy1) / ry);
  const Eigen::Vector2d v((-x1 - cx1) / rx, (-y1 - cy1) / ry);
  const double theta1 = std::atan2(u.y(), u.x());
  double delta = std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
  if (!sweep && delta > 0) delta -= 2.0 * kPi;
  if (sweep && delta < 0) delta += 2.0 * kPi;

  // Sagitta of one step on the largest canvas radius r: r (1 - cos(step / 2)) <= tolerance.
  const double r = std::max(rx, ry) * maxStretch(transform_);
  const double step =
      r > limits_.tolerance ? 2.0 * std::acos(1.0 - limits_.tolerance / r) : kPi / 2.0;
  const int n = segmentsFor(std::abs(delta) / step);
  for (int k = 1; k < n; ++k) {
    const double theta = theta1 + delta * k / n;
    const double ex = rx * std::cos(theta), ey = ry * std::sin(theta);
    addCanvasPoint(transform_ * Eigen::Vector2d(centre.x() + cos_phi * ex - sin_phi * ey,
                                                centre.y() + sin_phi * ex + cos_phi * ey));
  }
  addCanvasPoint(transform_ * p);
  drawn_ = true;
  current_ = p;
}

void PathBuilder::ellipse(const Eigen::Vector2d& centre, double rx, double ry) {
  moveTo(centre + Eigen::Vector2d(rx, 0));
  const double r = std::max(rx, ry) * maxStretch(transform_);
  const double step =
      r > limits_.tolerance ? 2.0 * std::acos(1.0 - limits_.tolerance / r) : kPi / 2.0;
  const int n = std::max(4, segmentsFor(2.0 * kPi / step));
  for (int k = 1; k < n; ++k) {
    const double theta = 2.0 * kPi * k / n;
    addCanvasPoint(transform_ * Eigen::Vector2d(centre.x() + rx * std::cos(theta),
                                                centre.y() + ry * std::sin(theta)));
  }
  drawn_ = true;
  close();
}

void PathBuilder::close() {
  if (!open_) return;
  if (subpath_.points.back() != subpath_.points.front()) {
    addCanvasPoint(subpath_.points.front());
  }
  subpath_.closed = true;
  drawn_ = true;
  finish();
  current_ = start_;
}

void PathBuilder::finish() {
  if (open_ && drawn_) out_.push_back(std::move(subpath_));
  subpath_ = Subpath();
  open_ = false;
  drawn_ = false;
}

void parsePathData(std::string_view d, PathBuilder& builder) {
  Scanner scanner(d, "path data");
  char command = 0;
  bool previous_cubic = false, previous_quadratic = false;
  Eigen::Vector2d last_control = Eigen::Vector2d::Zero();
  for (;;) {
    scanner.skipSeparator();
    if (scanner.atEnd()) break;
    const char c = scanner.peek();
    if (std::isalpha(static_cast<unsigned char>(c))) {
      if (std::string_view("MmLlHhVvCcSsQqTtAaZz").find(c) == std::string_view::npos) {
        scanner.fail(std::string("unknown command '") + c + "'");
      }
      if (command == 0 && c != 'M' && c != 'm') scanner.fail("path data must begin with M or m");
      command = c;
      scanner.advance();
    } else if (scanner.atNumberStart() && command != 0 && command != 'Z' && command != 'z') {
      // Implicit repetition; after a moveto the pairs are linetos.
      if (command == 'M') command = 'L';
      if (command == 'm') command = 'l';
    } else {
      scanner.fail(command == 0 ? "path data must begin with M or m" : "expected a command");
    }

    const bool relative = std::islower(static_cast<unsigned char>(command));
    const Eigen::Vector2d base = relative ? builder.currentPoint() : Eigen::Vector2d::Zero();
    auto point = [&]() {
      const double x = scanner.nextNumber();
      const double y = scanner.nextNumber();
      return Eigen::Vector2d(base.x() + x, base.y() + y);
    };
    bool cubic = false, quadratic = false;
    switch (std::toupper(static_cast<unsigned char>(command))) {
      case 'M':
        builder.moveTo(point());
        break;
      case 'L':
        builder.lineTo(point());
        break;
      case 'H': {
        const double x = scanner.nextNumber();
        builder.lineTo(Eigen::Vector2d(relative ? base.x() + x : x, builder.currentPoint().y()));
        break;
      }
      case 'V': {
        const double y = scanner.nextNumber();
        builder.lineTo(Eigen::Vector2d(builder.currentPoint().x(), relative ? base.y() + y : y));
        break;
      }
      case 'C': {
        const Eigen::Vector2d c1 = point(), c2 = point(), p = point();
        builder.cubicTo(c1, c2, p);
        last_control = c2;
        cubic = true;
        break;
      }
      case 'S': {
        const Eigen::Vector2d current = builder.currentPoint();
        const Eigen::Vector2d c1 =
            previous_cubic ? Eigen::Vector2d(2.0 * current - last_control) : current;
        const Eigen::Vector2d c2 = point(), p = point();
        builder.cubicTo(c1, c2, p);
        last_control = c2;
        cubic = true;
        break;
      }
      case 'Q': {
        const Eigen::Vector2d c1 = point(), p = point();
        builder.quadraticTo(c1, p);
        last_control = c1;
        quadratic = true;
        break;
      }
      case 'T': {
        const Eigen::Vector2d current = builder.currentPoint();
        const Eigen::Vector2d c1 =
            previous_quadratic ? Eigen::Vector2d(2.0 * current - last_control) : current;
        builder.quadraticTo(c1, point());
        last_control = c1;
        quadratic = true;
        break;
      }
      case 'A': {
        const double rx = scanner.nextNumber(), ry = scanner.nextNumber();
        const double rotation = scanner.nextNumber();
        const bool large_arc = scanner.nextFlag(), sweep = scanner.nextFlag();
        builder.arcTo(rx, ry, rotation, large_arc, sweep, point());
        break;
      }
      case 'Z':
        builder.close();
        break;
    }
    previous_cubic = cubic;
    previous_quadratic = quadratic;
  }
  builder.finish();
}

}  // namespace mannequin::sketch::detail
