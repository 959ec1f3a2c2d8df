// A small pull parser for the XML that SVG files are (internal to the
// sketch module). It knows elements, attributes in ' or " quotes, comments,
// CDATA, processing instructions, a DOCTYPE with an internal subset (whose
// general entities it expands once, never recursively), the predefined
// entities and character references. It checks well-formedness (matching
// tags, one root, nothing but markup outside it) and bounds nesting depth,
// element count and expanded size, throwing InputError with a line number.
// Namespaces are left to the caller: names come back as written ("svg:path").
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace mannequin::sketch::detail {

struct XmlLimits {
  int max_depth = 256;
  std::size_t max_elements = 1'000'000;
  std::size_t max_expanded_bytes = 128u << 20;  // text and attribute values after entities
};

struct XmlAttribute {
  std::string name;
  std::string value;  // entities expanded, whitespace normalised
};

struct XmlEvent {
  enum class Kind { kStartElement, kEndElement, kText, kEndOfDocument };
  Kind kind = Kind::kEndOfDocument;
  std::string name;                      // start and end elements
  std::vector<XmlAttribute> attributes;  // start element
  std::string text;                      // text and CDATA, entities expanded
  int line = 1;                          // where the event starts, 1-based

  const std::string* attribute(std::string_view attribute_name) const;
};

class XmlReader {
 public:
  XmlReader(std::string_view text, const XmlLimits& limits);

  // The next event; kEndOfDocument once the root is closed and the rest is
  // checked. A self-closing element gives a start and then an end event.
  const XmlEvent& next();
  // Elements open around the last event (the root counts 1).
  int depth() const { return static_cast<int>(open_.size()); }
  // 1-based line of a byte offset.
  int lineAt(std::size_t offset) const;

  [[noreturn]] void fail(const std::string& message) const;

 private:
  struct OpenElement {
    std::string name;
    int line;
  };
  bool startsWith(std::string_view prefix) const;
  void skipWhitespace();
  void skipPast(std::string_view terminator, const char* what);
  std::string_view readName();
  void readDoctype();
  void readStartTag();
  void readEndTag();
  void appendDecoded(std::string_view raw, std::string& out, bool attribute);
  void advanceLine(std::size_t to);

  std::string_view text_;
  XmlLimits limits_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::size_t line_pos_ = 0;  // line_ is the line of offset line_pos_
  std::vector<OpenElement> open_;
  std::unordered_map<std::string, std::string> entities_;
  std::size_t elements_ = 0;
  std::size_t expanded_bytes_ = 0;
  bool root_seen_ = false;
  bool pending_end_ = false;
  XmlEvent event_;
};

}  // namespace mannequin::sketch::detail
