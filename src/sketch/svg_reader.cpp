// readSvg: walks the XML events keeping a stack of inherited state (the
// current transform, stroke, stroke-width, visibility and our data-*
// labels), and turns every stroked shape into strokes.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <unordered_map>

#include "mannequin/core/error.h"
#include "mannequin/sketch/svg.h"
#include "svg_geometry.h"
#include "xml_reader.h"

namespace mannequin::sketch {

using detail::XmlEvent;

bool SvgReadOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* message) {
    if (why) *why = message;
    return false;
  };
  if (!(flatten_tolerance >= 0.01 && flatten_tolerance <= 100)) {
    return bad("flatten_tolerance must be in [0.01, 100] px");
  }
  if (max_depth < 1) return bad("max_depth must be at least 1");
  if (max_bytes == 0 || max_elements == 0 || max_nodes == 0 || max_strokes == 0) {
    return bad("the limits must be positive");
  }
  if (max_segments_per_curve < 1) return bad("max_segments_per_curve must be at least 1");
  return true;
}

namespace {

constexpr std::string_view kSvgNamespace = "http://www.w3.org/2000/svg";

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// The presentation properties the reader uses; the cascade is presentation
// attribute < <style> rule < style attribute.
enum Property {
  kStroke,
  kStrokeWidth,
  kStrokeOpacity,
  kDisplay,
  kVisibility,
  kOpacity,
  kPropertyCount
};
constexpr std::array<std::string_view, kPropertyCount> kPropertyNames = {
    "stroke", "stroke-width", "stroke-opacity", "display", "visibility", "opacity"};

int propertyIndex(std::string_view name) {
  for (int i = 0; i < kPropertyCount; ++i) {
    if (kPropertyNames[i] == name) return i;
  }
  return -1;
}

using Declarations = std::array<std::optional<std::string>, kPropertyCount>;

// "stroke: #000; stroke-width: 2px" -> the properties we know.
void parseDeclarations(std::string_view text,
                       const std::function<void(int, std::string_view)>& assign) {
  while (!text.empty()) {
    const std::size_t semi = std::min(text.find(';'), text.size());
    const std::string_view declaration = text.substr(0, semi);
    text.remove_prefix(std::min(semi + 1, text.size()));
    const std::size_t colon = declaration.find(':');
    if (colon == std::string_view::npos) continue;
    const int property = propertyIndex(trim(declaration.substr(0, colon)));
    if (property < 0) continue;
    std::string_view value = trim(declaration.substr(colon + 1));
    if (const std::size_t bang = value.find('!'); bang != std::string_view::npos) {
      value = trim(value.substr(0, bang));  // !important
    }
    assign(property, value);
  }
}

// Rules of <style> sheets with simple selectors: tag, .class, #id,
// tag.class, * (rules with other selectors are ignored).
class StyleSheet {
 public:
  void add(std::string_view css) {
    // Drop comments.
    std::string text;
    for (std::size_t i = 0; i < css.size();) {
      if (css.substr(i, 2) == "/*") {
        const std::size_t end = css.find("*/", i + 2);
        i = end == std::string_view::npos ? css.size() : end + 2;
      } else {
        text += css[i++];
      }
    }
    std::string_view rest = text;
    while (!rest.empty()) {
      const std::size_t open = rest.find('{');
      if (open == std::string_view::npos) break;
      const std::string_view selectors = trim(rest.substr(0, open));
      // Find the matching '}' (at-rules like @media nest blocks).
      std::size_t depth = 0, close = open;
      for (; close < rest.size(); ++close) {
        if (rest[close] == '{') ++depth;
        if (rest[close] == '}' && --depth == 0) break;
      }
      const std::string_view body = rest.substr(open + 1, std::min(close, rest.size()) - open - 1);
      rest.remove_prefix(std::min(close + 1, rest.size()));
      if (selectors.starts_with('@')) continue;
      std::string_view list = selectors;
      while (!list.empty()) {
        const std::size_t comma = std::min(list.find(','), list.size());
        addRule(trim(list.substr(0, comma)), body);
        list.remove_prefix(std::min(comma + 1, list.size()));
      }
    }
  }

  bool empty() const { return rules_.empty(); }

  // Winning declarations for an element.
  void apply(std::string_view tag, const std::string* id, const std::string* classes,
             Declarations& out) const {
    if (rules_.empty()) return;
    std::array<std::pair<int, int>, kPropertyCount> best;  // (specificity, order)
    best.fill({-1, -1});
    auto match = [&](const std::string& key) {
      const auto it = rules_.find(key);
      if (it == rules_.end()) return;
      for (const Declaration& d : it->second) {
        const std::pair<int, int> rank(d.specificity, d.order);
        if (rank > best[d.property]) {
          best[d.property] = rank;
          out[d.property] = d.value;
        }
      }
    };
    match("*");
    match(std::string(tag));
    if (classes) {
      std::string_view list = *classes;
      while (!list.empty()) {
        while (!list.empty() && isSpace(list.front())) list.remove_prefix(1);
        const std::size_t end = std::min(list.find(' '), list.size());
        if (end > 0) {
          const std::string name(list.substr(0, end));
          match("." + name);
          match(std::string(tag) + "." + name);
        }
        list.remove_prefix(end);
      }
    }
    if (id) match("#" + *id);
  }

 private:
  struct Declaration {
    int property, specificity, order;
    std::string value;
  };
  void addRule(std::string_view selector, std::string_view body) {
    if (selector.empty()) return;
    for (char c : selector) {
      if (isSpace(c) || c == '>' || c == '+' || c == '~' || c == '[' || c == ':') return;
    }
    int specificity = 0;
    if (selector == "*") {
      specificity = 0;
    } else if (selector.starts_with('#')) {
      specificity = 100;
    } else if (selector.starts_with('.')) {
      if (selector.find('.', 1) != std::string_view::npos ||
          selector.find('#') != std::string_view::npos)
        return;
      specificity = 10;
    } else {
      const std::size_t dot = selector.find('.');
      if (selector.find('#') != std::string_view::npos) return;
      if (dot != std::string_view::npos && selector.find('.', dot + 1) != std::string_view::npos)
        return;
      specificity = dot == std::string_view::npos ? 1 : 11;
    }
    std::vector<Declaration>& list = rules_[std::string(selector)];
    parseDeclarations(body, [&](int property, std::string_view value) {
      list.push_back({property, specificity, order_++, std::string(value)});
    });
  }
  std::unordered_map<std::string, std::vector<Declaration>> rules_;
  int order_ = 0;
};

// What an element inherits from its ancestors.
struct Context {
  Eigen::Affine2d transform = Eigen::Affine2d::Identity();  // user units -> canvas px
  Eigen::Vector2d viewport = Eigen::Vector2d(100, 100);     // user units, for percentages
  bool skip = false;          // a non-rendered subtree (defs, display:none, foreign)
  bool stroke_paint = false;  // stroke set and not none
  double stroke_opacity = 1.0;
  double stroke_width = 1.0;  // user units of the element that uses it
  bool visible = true;
  std::optional<body::BodyPart> part;
  LineType line_type = LineType::kUnknown;
  std::optional<int> joint;
};

bool isShape(std::string_view tag) {
  return tag == "path" || tag == "line" || tag == "polyline" || tag == "polygon" ||
         tag == "circle" || tag == "ellipse" || tag == "rect";
}

bool isNonRendered(std::string_view tag) {
  static const std::array<std::string_view, 20> kTags = {
      "defs",           "symbol", "clipPath", "mask",  "pattern", "marker", "linearGradient",
      "radialGradient", "filter", "metadata", "title", "desc",    "text",   "foreignObject",
      "script",         "image",  "use",      "font",  "view",    "cursor"};
  return std::find(kTags.begin(), kTags.end(), tag) != kTags.end();
}

class SvgReader {
 public:
  SvgReader(std::string_view text, const SvgReadOptions& options) : text_(text), options_(options) {
    limits_.max_depth = options.max_depth;
    limits_.max_elements = options.max_elements;
    limits_.max_expanded_bytes = 2 * options.max_bytes;
  }

  Sketch read() {
    if (text_.size() > options_.max_bytes) {
      throw InputError("SVG: the file is larger than " + std::to_string(options_.max_bytes) +
                       " bytes (the reader's limit)");
    }
    if (text_.find("<style") != std::string_view::npos ||
        text_.find(":style") != std::string_view::npos) {
      collectStyleSheets();
    }
    detail::XmlReader xml(text_, limits_);
    std::vector<Context> stack;
    int line = 1;
    try {
      for (;;) {
        const XmlEvent& event = xml.next();
        line = event.line;
        if (event.kind == XmlEvent::Kind::kEndOfDocument) break;
        if (event.kind == XmlEvent::Kind::kText) continue;
        if (event.kind == XmlEvent::Kind::kEndElement) {
          stack.pop_back();
          continue;
        }
        if (stack.empty()) {
          readRoot(event, stack);
          continue;
        }
        const Context& parent = stack.back();
        if (parent.skip) {
          stack.push_back(parent);
          continue;
        }
        stack.push_back(enter(event, parent));
      }
    } catch (const InputError& e) {
      const std::string message = e.what();
      throw InputError("SVG: " + (message.starts_with("line ")
                                      ? message
                                      : "line " + std::to_string(line) + ": " + message));
    }
    finishCanvas();
    validateSketch(sketch_, "SVG");
    return std::move(sketch_);
  }

 private:
  // <style> sheets apply wherever they are in the document: gather them first.
  void collectStyleSheets() {
    detail::XmlReader xml(text_, limits_);
    int style_depth = 0;
    std::string css;
    try {
      for (;;) {
        const XmlEvent& event = xml.next();
        if (event.kind == XmlEvent::Kind::kEndOfDocument) break;
        if (event.kind == XmlEvent::Kind::kStartElement) {
          if (style_depth > 0 || localName(event.name) == "style") ++style_depth;
        } else if (event.kind == XmlEvent::Kind::kEndElement) {
          if (style_depth > 0 && --style_depth == 0) {
            sheet_.add(css);
            css.clear();
          }
        } else if (style_depth > 0) {
          css += event.text;
        }
      }
    } catch (const InputError& e) {
      const std::string message = e.what();
      throw InputError("SVG: " + message);
    }
  }

  // "svg:path" -> "path" when svg is bound to the SVG namespace; "" for
  // elements of other namespaces (Inkscape's, RDF metadata).
  std::string_view localName(std::string_view name) const {
    const std::size_t colon = name.find(':');
    if (colon == std::string_view::npos) return name;
    const std::string prefix(name.substr(0, colon));
    return svg_prefixes_.contains(prefix) || prefix == "svg" ? name.substr(colon + 1)
                                                             : std::string_view();
  }

  void noteNamespaces(const XmlEvent& event) {
    for (const detail::XmlAttribute& a : event.attributes) {
      if (a.name.starts_with("xmlns:") && a.value == kSvgNamespace) {
        svg_prefixes_.insert(a.name.substr(6));
      }
    }
  }

  Declarations declarations(const XmlEvent& event, std::string_view tag) const {
    Declarations d;
    for (const detail::XmlAttribute& a : event.attributes) {
      const int property = propertyIndex(a.name);
      if (property >= 0) d[property] = std::string(trim(a.value));
    }
    sheet_.apply(tag, event.attribute("id"), event.attribute("class"), d);
    if (const std::string* style = event.attribute("style")) {
      parseDeclarations(
          *style, [&](int property, std::string_view value) { d[property] = std::string(value); });
    }
    for (auto& value : d) {
      if (value && *value == "inherit") value.reset();
    }
    return d;
  }

  double percentBaseDiagonal(const Context& c) const { return c.viewport.norm() / std::sqrt(2.0); }

  // Presentation properties and labels of an element, on top of its parent's.
  void applyProperties(const XmlEvent& event, std::string_view tag, Context& c) const {
    const Declarations d = declarations(event, tag);
    if (d[kDisplay] && trim(*d[kDisplay]) == "none") c.skip = true;
    if (d[kOpacity] && parseOpacity(*d[kOpacity], "opacity") <= 0.0) c.skip = true;
    if (d[kStroke]) {
      const std::string_view v = trim(*d[kStroke]);
      c.stroke_paint = !(v == "none" || v == "transparent" || v.empty());
    }
    if (d[kStrokeOpacity]) c.stroke_opacity = parseOpacity(*d[kStrokeOpacity], "stroke-opacity");
    if (d[kStrokeWidth]) {
      const double w =
          detail::parseLength(*d[kStrokeWidth], "stroke-width", percentBaseDiagonal(c));
      if (w < 0) throw InputError("stroke-width must not be negative");
      c.stroke_width = w;
    }
    if (d[kVisibility]) {
      const std::string_view v = trim(*d[kVisibility]);
      c.visible = !(v == "hidden" || v == "collapse");
    }
    if (const std::string* part = event.attribute("data-part")) {
      const std::string_view name = trim(*part);
      if (name == "unknown" || name.empty()) {
        c.part.reset();
      } else if (auto p = body::bodyPartFromName(name)) {
        c.part = p;
      } else {
        std::string names;
        for (int i = 0; i < body::kBodyPartCount; ++i) {
          names +=
              (i ? ", " : "") + std::string(body::bodyPartName(static_cast<body::BodyPart>(i)));
        }
        throw InputError("data-part \"" + std::string(name) + "\" is not a body part (" + names +
                         ", unknown)");
      }
    }
    if (const std::string* type = event.attribute("data-line-type")) {
      const std::string_view name = trim(*type);
      const auto t = lineTypeFromName(name);
      if (!t) {
        throw InputError("data-line-type \"" + std::string(name) +
                         "\" is not a line type (silhouette, contour, crease, border, "
                         "head_cross, joint, unknown)");
      }
      c.line_type = *t;
    }
    if (const std::string* joint = event.attribute("data-joint")) {
      const double j = detail::parseNumber(*joint, "data-joint");
      if (j != std::floor(j) || j < 0 || j >= body::kJointCount) {
        throw InputError("data-joint must be a joint index 0.." +
                         std::to_string(body::kJointCount - 1));
      }
      c.joint = static_cast<int>(j);
    }
  }

  static double parseOpacity(std::string_view text, std::string_view what) {
    const std::string_view t = trim(text);
    const double v = t.ends_with('%') ? detail::parseNumber(t.substr(0, t.size() - 1), what) / 100.0
                                      : detail::parseNumber(t, what);
    return std::clamp(v, 0.0, 1.0);
  }

  // preserveAspectRatio: the viewBox -> viewport transform.
  static Eigen::Affine2d viewBoxTransform(const Eigen::AlignedBox2d& view_box,
                                          const Eigen::Vector2d& viewport,
                                          const std::string* preserve) {
    std::string_view align = "xMidYMid";
    bool slice = false;
    if (preserve) {
      std::string_view p = trim(*preserve);
      if (p.starts_with("defer")) p = trim(p.substr(5));
      const std::size_t space = std::min(p.find(' '), p.size());
      align = p.substr(0, space);
      slice = trim(p.substr(space)) == "slice";
    }
    const Eigen::Vector2d size = view_box.sizes();
    Eigen::Affine2d t = Eigen::Affine2d::Identity();
    if (align == "none") {
      const Eigen::Vector2d s(viewport.x() / size.x(), viewport.y() / size.y());
      t.scale(s);
      t.translate(-view_box.min());
      return t;
    }
    const double sx = viewport.x() / size.x(), sy = viewport.y() / size.y();
    const double s = slice ? std::max(sx, sy) : std::min(sx, sy);
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();
    const Eigen::Vector2d spare = viewport - s * size;
    if (align.size() == 8) {
      const std::string_view ax = align.substr(1, 3), ay = align.substr(5, 3);
      offset.x() = ax == "Mid" ? spare.x() / 2 : ax == "Max" ? spare.x() : 0.0;
      offset.y() = ay == "Mid" ? spare.y() / 2 : ay == "Max" ? spare.y() : 0.0;
    } else {
      offset = spare / 2;
    }
    t.translate(offset).scale(s).translate(-view_box.min());
    return t;
  }

  static std::optional<Eigen::AlignedBox2d> readViewBox(const XmlEvent& event) {
    const std::string* text = event.attribute("viewBox");
    if (!text) return std::nullopt;
    const std::vector<double> v = detail::parseNumberList(*text, "viewBox");
    if (v.size() != 4) throw InputError("viewBox must have 4 numbers: min-x min-y width height");
    if (!(v[2] > 0 && v[3] > 0)) throw InputError("viewBox width and height must be positive");
    return Eigen::AlignedBox2d(Eigen::Vector2d(v[0], v[1]),
                               Eigen::Vector2d(v[0] + v[2], v[1] + v[3]));
  }

  // A width or height of the root or a nested <svg>; nullopt if absent or a percentage
  // without a base.
  static std::optional<double> readSize(const XmlEvent& event, const char* name,
                                        std::optional<double> percent_base) {
    const std::string* text = event.attribute(name);
    if (!text || trim(*text).empty() || trim(*text) == "auto") return std::nullopt;
    if (trim(*text).ends_with('%') && !percent_base) return std::nullopt;
    const double v = detail::parseLength(*text, name, percent_base.value_or(0.0));
    if (!(v > 0)) throw InputError(std::string("the svg ") + name + " must be positive");
    return v;
  }

  void readRoot(const XmlEvent& event, std::vector<Context>& stack) {
    noteNamespaces(event);
    if (localName(event.name) != "svg") {
      throw InputError("not an SVG document: the root element is <" + event.name + ">");
    }
    Context c;
    applyProperties(event, "svg", c);
    const std::optional<Eigen::AlignedBox2d> view_box = readViewBox(event);
    std::optional<double> width = readSize(event, "width", std::nullopt);
    std::optional<double> height = readSize(event, "height", std::nullopt);
    if (view_box) {
      const double aspect = view_box->sizes().x() / view_box->sizes().y();
      if (width && !height) height = *width / aspect;
      if (height && !width) width = *height * aspect;
      if (!width) {
        width = view_box->sizes().x();
        height = view_box->sizes().y();
      }
      c.transform = viewBoxTransform(*view_box, Eigen::Vector2d(*width, *height),
                                     event.attribute("preserveAspectRatio"));
      c.viewport = view_box->sizes();
    } else if (width && height) {
      c.viewport = Eigen::Vector2d(*width, *height);
    }
    if (width && height) {
      sketch_.width = *width;
      sketch_.height = *height;
      canvas_known_ = true;
    }
    if (const std::string* transform = event.attribute("transform")) {
      c.transform = c.transform * detail::parseTransformList(*transform);  // SVG 2
    }
    stack.push_back(c);
  }

  Context enter(const XmlEvent& event, const Context& parent) {
    noteNamespaces(event);
    Context c = parent;
    const std::string_view tag = localName(event.name);
    if (tag.empty() || isNonRendered(tag) || tag == "style") {
      c.skip = true;
      return c;
    }
    applyProperties(event, tag, c);
    if (c.skip) return c;
    if (tag == "svg") {  // a nested viewport
      const double x = attributeLength(event, "x", parent.viewport.x(), 0.0);
      const double y = attributeLength(event, "y", parent.viewport.y(), 0.0);
      const Eigen::Vector2d viewport(
          readSize(event, "width", parent.viewport.x()).value_or(parent.viewport.x()),
          readSize(event, "height", parent.viewport.y()).value_or(parent.viewport.y()));
      c.transform.translate(Eigen::Vector2d(x, y));
      if (const auto view_box = readViewBox(event)) {
        c.transform = c.transform *
                      viewBoxTransform(*view_box, viewport, event.attribute("preserveAspectRatio"));
        c.viewport = view_box->sizes();
      } else {
        c.viewport = viewport;
      }
    }
    if (const std::string* transform = event.attribute("transform")) {
      c.transform = c.transform * detail::parseTransformList(*transform);
    }
    if (isShape(tag) && c.stroke_paint && c.stroke_opacity > 0.0 && c.stroke_width > 0.0 &&
        c.visible) {
      readShape(event, tag, c);
    }
    return c;
  }

  static double attributeLength(const XmlEvent& event, const char* name, double percent_base,
                                double fallback) {
    const std::string* text = event.attribute(name);
    if (!text || trim(*text).empty()) return fallback;
    return detail::parseLength(*text, name, percent_base);
  }

  void readShape(const XmlEvent& event, std::string_view tag, const Context& c) {
    std::vector<detail::Subpath> subpaths;
    detail::PathBuilder::Limits limits;
    limits.tolerance = options_.flatten_tolerance;
    limits.max_segments_per_curve = options_.max_segments_per_curve;
    limits.max_nodes = options_.max_nodes;
    detail::PathBuilder builder(c.transform, limits, node_count_, subpaths);
    const double w = c.viewport.x(), h = c.viewport.y(), diagonal = percentBaseDiagonal(c);
    auto length = [&](const char* name, double base) {
      return attributeLength(event, name, base, 0.0);
    };
    auto nonNegative = [&](double v, const char* name) {
      if (v < 0) throw InputError("<" + std::string(tag) + "> " + name + " must not be negative");
      return v;
    };

    if (tag == "path") {
      if (const std::string* d = event.attribute("d")) detail::parsePathData(*d, builder);
    } else if (tag == "line") {
      builder.moveTo(Eigen::Vector2d(length("x1", w), length("y1", h)));
      builder.lineTo(Eigen::Vector2d(length("x2", w), length("y2", h)));
      builder.finish();
    } else if (tag == "polyline" || tag == "polygon") {
      const std::string* text = event.attribute("points");
      const std::vector<double> v =
          text ? detail::parseNumberList(*text, "points") : std::vector<double>();
      if (v.size() % 2 != 0) {
        throw InputError("<" + std::string(tag) + "> points has an odd number of coordinates (" +
                         std::to_string(v.size()) + ")");
      }
      if (v.size() >= 4) {
        builder.moveTo(Eigen::Vector2d(v[0], v[1]));
        for (std::size_t i = 2; i < v.size(); i += 2)
          builder.lineTo(Eigen::Vector2d(v[i], v[i + 1]));
        if (tag == "polygon") builder.close();
        builder.finish();
      }
    } else if (tag == "circle") {
      const double r = nonNegative(length("r", diagonal), "r");
      if (r > 0) builder.ellipse(Eigen::Vector2d(length("cx", w), length("cy", h)), r, r);
    } else if (tag == "ellipse") {
      const double rx = nonNegative(length("rx", w), "rx"), ry = nonNegative(length("ry", h), "ry");
      if (rx > 0 && ry > 0)
        builder.ellipse(Eigen::Vector2d(length("cx", w), length("cy", h)), rx, ry);
    } else if (tag == "rect") {
      const double x = length("x", w), y = length("y", h);
      const double rw = nonNegative(length("width", w), "width");
      const double rh = nonNegative(length("height", h), "height");
      const bool has_rx = event.attribute("rx") != nullptr,
                 has_ry = event.attribute("ry") != nullptr;
      double rx = nonNegative(length("rx", w), "rx"), ry = nonNegative(length("ry", h), "ry");
      if (has_rx && !has_ry) ry = rx;
      if (has_ry && !has_rx) rx = ry;
      rx = std::min(rx, rw / 2);
      ry = std::min(ry, rh / 2);
      if (rw > 0 && rh > 0) {
        if (rx > 0 && ry > 0) {
          builder.moveTo(Eigen::Vector2d(x + rx, y));
          builder.lineTo(Eigen::Vector2d(x + rw - rx, y));
          builder.arcTo(rx, ry, 0, false, true, Eigen::Vector2d(x + rw, y + ry));
          builder.lineTo(Eigen::Vector2d(x + rw, y + rh - ry));
          builder.arcTo(rx, ry, 0, false, true, Eigen::Vector2d(x + rw - rx, y + rh));
          builder.lineTo(Eigen::Vector2d(x + rx, y + rh));
          builder.arcTo(rx, ry, 0, false, true, Eigen::Vector2d(x, y + rh - ry));
          builder.lineTo(Eigen::Vector2d(x, y + ry));
          builder.arcTo(rx, ry, 0, false, true, Eigen::Vector2d(x + rx, y));
        } else {
          builder.moveTo(Eigen::Vector2d(x, y));
          builder.lineTo(Eigen::Vector2d(x + rw, y));
          builder.lineTo(Eigen::Vector2d(x + rw, y + rh));
          builder.lineTo(Eigen::Vector2d(x, y + rh));
        }
        builder.close();
      }
    }
    if (subpaths.empty()) return;
    addStrokes(event, tag, c, subpaths);
  }

  // Per-node data-* lists, split over the element's subpaths in order.
  void addStrokes(const XmlEvent& event, std::string_view tag, const Context& c,
                  std::vector<detail::Subpath>& subpaths) {
    std::size_t total = 0;
    for (const detail::Subpath& s : subpaths) total += s.points.size();
    auto perNode = [&](const char* name) -> std::vector<double> {
      const std::string* text = event.attribute(name);
      if (!text) return {};
      std::vector<double> values = detail::parseNumberList(*text, name);
      if (values.size() != total) {
        throw InputError("<" + std::string(tag) + "> " + name + " has " +
                         std::to_string(values.size()) + " values but the shape has " +
                         std::to_string(total) + " nodes");
      }
      return values;
    };
    const std::vector<double> visible = perNode("data-visible");
    const std::vector<double> pressure = perNode("data-pressure");
    const std::vector<double> time = perNode("data-t");
    for (double v : visible) {
      if (v != 0.0 && v != 1.0) throw InputError("data-visible must be a list of 0 and 1");
    }
    const double width = c.stroke_width * std::sqrt(std::abs(c.transform.linear().determinant()));
    std::size_t node = 0;
    for (detail::Subpath& subpath : subpaths) {
      if (sketch_.strokes.size() >= options_.max_strokes) {
        throw InputError("the drawing has more than " + std::to_string(options_.max_strokes) +
                         " strokes (the reader's limit)");
      }
      Stroke stroke;
      const std::size_t n = subpath.points.size();
      stroke.points = std::move(subpath.points);
      auto slice = [&](const std::vector<double>& values, auto& out) {
        if (values.empty()) return;
        out.assign(values.begin() + node, values.begin() + node + n);
      };
      slice(visible, stroke.visible);
      slice(pressure, stroke.pressure);
      slice(time, stroke.time);
      node += n;
      stroke.part = c.part;
      stroke.line_type = c.line_type;
      stroke.joint = c.joint;
      stroke.width = width;
      sketch_.strokes.push_back(std::move(stroke));
    }
  }

  void finishCanvas() {
    if (canvas_known_) return;
    const Eigen::AlignedBox2d box = boundingBox(sketch_);
    sketch_.width = box.isEmpty() ? 1.0 : std::max(1.0, box.max().x());
    sketch_.height = box.isEmpty() ? 1.0 : std::max(1.0, box.max().y());
  }

  std::string_view text_;
  SvgReadOptions options_;
  detail::XmlLimits limits_;
  StyleSheet sheet_;
  std::set<std::string> svg_prefixes_;
  Sketch sketch_;
  bool canvas_known_ = false;
  std::size_t node_count_ = 0;
};

}  // namespace

Sketch readSvg(std::string_view text, const SvgReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("SVG read options: " + why);
  return SvgReader(text, options).read();
}

Sketch readSvgFile(const std::filesystem::path& path, const SvgReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path.string() + ": cannot read the file");
  if (static_cast<std::size_t>(size) > options.max_bytes) {
    throw InputError(path.string() + ": the file is larger than " +
                     std::to_string(options.max_bytes) + " bytes (the reader's limit)");
  }
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  try {
    return readSvg(text, options);
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what());
  }
}

}  // namespace mannequin::sketch
