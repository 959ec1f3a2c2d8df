#include "xml_reader.h"

#include <algorithm>
#include <charconv>

#include "mannequin/core/error.h"

namespace mannequin::sketch::detail {

namespace {

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

bool isNameStart(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' || u >= 0x80;
}

bool isNameChar(char c) {
  return isNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}

void appendUtf8(unsigned long code, std::string& out) {
  if (code < 0x80) {
    out += static_cast<char>(code);
  } else if (code < 0x800) {
    out += static_cast<char>(0xC0 | (code >> 6));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else if (code < 0x10000) {
    out += static_cast<char>(0xE0 | (code >> 12));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (code >> 18));
    out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

std::string shown(std::string_view s) {
  std::string out(s.substr(0, 24));
  for (char& c : out) {
    if (isSpace(c)) c = ' ';
  }
  return s.size() > 24 ? out + "..." : out;
}

}  // namespace

const std::string* XmlEvent::attribute(std::string_view attribute_name) const {
  for (const XmlAttribute& a : attributes) {
    if (a.name == attribute_name) return &a.value;
  }
  return nullptr;
}

XmlReader::XmlReader(std::string_view text, const XmlLimits& limits)
    : text_(text), limits_(limits) {
  if (text_.starts_with("\xEF\xBB\xBF")) pos_ = 3;  // UTF-8 byte order mark
  line_pos_ = pos_;
}

int XmlReader::lineAt(std::size_t offset) const {
  offset = std::min(offset, text_.size());
  if (offset >= line_pos_) {
    return line_ +
           static_cast<int>(std::count(text_.begin() + line_pos_, text_.begin() + offset, '\n'));
  }
  return 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + offset, '\n'));
}

void XmlReader::advanceLine(std::size_t to) {
  if (to > line_pos_) {
    line_ += static_cast<int>(std::count(text_.begin() + line_pos_, text_.begin() + to, '\n'));
    line_pos_ = to;
  }
}

void XmlReader::fail(const std::string& message) const {
  throw InputError("line " + std::to_string(lineAt(pos_)) + ": " + message);
}

bool XmlReader::startsWith(std::string_view prefix) const {
  return text_.substr(pos_).starts_with(prefix);
}

void XmlReader::skipWhitespace() {
  while (pos_ < text_.size() && isSpace(text_[pos_])) ++pos_;
}

void XmlReader::skipPast(std::string_view terminator, const char* what) {
  const std::size_t end = text_.find(terminator, pos_);
  if (end == std::string_view::npos) fail(std::string("unterminated ") + what);
  pos_ = end + terminator.size();
}

std::string_view XmlReader::readName() {
  const std::size_t start = pos_;
  if (pos_ >= text_.size() || !isNameStart(text_[pos_])) {
    fail("expected a name, found \"" + shown(text_.substr(pos_)) + "\"");
  }
  while (pos_ < text_.size() && isNameChar(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

void XmlReader::appendDecoded(std::string_view raw, std::string& out, bool attribute) {
  std::size_t i = 0;
  while (i < raw.size()) {
    const std::size_t amp = raw.find('&', i);
    const std::size_t stop = std::min(amp, raw.size());
    if (attribute) {
      for (std::size_t k = i; k < stop; ++k) out += isSpace(raw[k]) ? ' ' : raw[k];
    } else {
      out.append(raw.substr(i, stop - i));
    }
    if (amp == std::string_view::npos) break;
    const std::size_t semi = raw.find(';', amp);
    if (semi == std::string_view::npos || semi - amp > 64) {
      fail("a bare '&' (write &amp;) near \"" + shown(raw.substr(amp)) + "\"");
    }
    const std::string_view ref = raw.substr(amp + 1, semi - amp - 1);
    if (ref.starts_with('#')) {
      const bool hex = ref.size() > 1 && (ref[1] == 'x' || ref[1] == 'X');
      const std::string_view digits = ref.substr(hex ? 2 : 1);
      unsigned long code = 0;
      const auto [end, ec] =
          std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
      if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() ||
          code == 0 || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
        fail("bad character reference &" + std::string(ref) + ";");
      }
      appendUtf8(code, out);
    } else if (ref == "amp") {
      out += '&';
    } else if (ref == "lt") {
      out += '<';
    } else if (ref == "gt") {
      out += '>';
    } else if (ref == "quot") {
      out += '"';
    } else if (ref == "apos") {
      out += '\'';
    } else if (auto it = entities_.find(std::string(ref)); it != entities_.end()) {
      expanded_bytes_ += it->second.size();
      if (expanded_bytes_ > limits_.max_expanded_bytes) {
        fail("entity expansion exceeds " + std::to_string(limits_.max_expanded_bytes) + " bytes");
      }
      out += it->second;  // replacement text is used as written: no recursion
    } else {
      fail("unknown entity &" + std::string(ref) + ";");
    }
    i = semi + 1;
  }
  expanded_bytes_ += raw.size();
  if (expanded_bytes_ > limits_.max_expanded_bytes) {
    fail("the document expands to more than " + std::to_string(limits_.max_expanded_bytes) +
         " bytes");
  }
}

void XmlReader::readDoctype() {
  pos_ += 9;  // <!DOCTYPE
  // Name, external id (quoted literals) and an optional internal subset.
  while (pos_ < text_.size() && text_[pos_] != '>' && text_[pos_] != '[') {
    const char c = text_[pos_];
    if (c == '"' || c == '\'') {
      const std::size_t end = text_.find(c, pos_ + 1);
      if (end == std::string_view::npos) fail("unterminated DOCTYPE");
      pos_ = end + 1;
    } else {
      ++pos_;
    }
  }
  if (pos_ < text_.size() && text_[pos_] == '[') {
    ++pos_;
    for (;;) {
      skipWhitespace();
      if (pos_ >= text_.size()) fail("unterminated DOCTYPE internal subset");
      if (text_[pos_] == ']') {
        ++pos_;
        break;
      }
      if (startsWith("<!--")) {
        skipPast("-->", "comment");
      } else if (startsWith("<?")) {
        skipPast("?>", "processing instruction");
      } else if (startsWith("<!ENTITY")) {
        pos_ += 8;
        skipWhitespace();
        const bool parameter = pos_ < text_.size() && text_[pos_] == '%';
        if (parameter) {
          ++pos_;
          skipWhitespace();
        }
        const std::string name(readName());
        skipWhitespace();
        std::string value;
        bool internal = false;
        if (pos_ < text_.size() && (text_[pos_] == '"' || text_[pos_] == '\'')) {
          const char quote = text_[pos_];
          const std::size_t end = text_.find(quote, pos_ + 1);
          if (end == std::string_view::npos) fail("unterminated entity value");
          value.assign(text_.substr(pos_ + 1, end - pos_ - 1));
          pos_ = end + 1;
          internal = true;
        }
        // The rest of the declaration (external ids, NDATA) up to '>'.
        while (pos_ < text_.size() && text_[pos_] != '>') {
          const char c = text_[pos_];
          if (c == '"' || c == '\'') {
            const std::size_t end = text_.find(c, pos_ + 1);
            if (end == std::string_view::npos) fail("unterminated entity declaration");
            pos_ = end + 1;
          } else {
            ++pos_;
          }
        }
        if (pos_ >= text_.size()) fail("unterminated entity declaration");
        ++pos_;
        if (!parameter && internal && !entities_.contains(name)) {
          if (value.find('<') != std::string::npos) {
            fail("entity \"" + name + "\" contains markup, which is not supported");
          }
          entities_.emplace(name, std::move(value));
        }
      } else if (startsWith("<!")) {
        // ELEMENT, ATTLIST, NOTATION: skip to '>' outside quotes.
        pos_ += 2;
        while (pos_ < text_.size() && text_[pos_] != '>') {
          const char c = text_[pos_];
          if (c == '"' || c == '\'') {
            const std::size_t end = text_.find(c, pos_ + 1);
            if (end == std::string_view::npos) fail("unterminated declaration");
            pos_ = end + 1;
          } else {
            ++pos_;
          }
        }
        if (pos_ >= text_.size()) fail("unterminated declaration");
        ++pos_;
      } else if (text_[pos_] == '%') {
        readName();  // parameter entity reference: ignored
      } else {
        fail("unexpected \"" + shown(text_.substr(pos_)) + "\" in the DOCTYPE");
      }
    }
    skipWhitespace();
  }
  if (pos_ >= text_.size() || text_[pos_] != '>') fail("unterminated DOCTYPE");
  ++pos_;
}

void XmlReader::readStartTag() {
  ++pos_;  // <
  event_.kind = XmlEvent::Kind::kStartElement;
  event_.name.assign(readName());
  event_.attributes.clear();
  for (;;) {
    const std::size_t before = pos_;
    skipWhitespace();
    if (pos_ >= text_.size()) fail("unterminated start tag <" + event_.name + ">");
    if (text_[pos_] == '>') {
      ++pos_;
      break;
    }
    if (startsWith("/>")) {
      pos_ += 2;
      pending_end_ = true;
      break;
    }
    if (pos_ == before) {
      fail("expected whitespace before an attribute in <" + event_.name + ">, found \"" +
           shown(text_.substr(pos_)) + "\"");
    }
    XmlAttribute attribute;
    attribute.name.assign(readName());
    skipWhitespace();
    if (pos_ >= text_.size() || text_[pos_] != '=') {
      fail("attribute \"" + attribute.name + "\" of <" + event_.name + "> has no value");
    }
    ++pos_;
    skipWhitespace();
    if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\'')) {
      fail("the value of attribute \"" + attribute.name + "\" must be in quotes");
    }
    const char quote = text_[pos_];
    const std::size_t end = text_.find(quote, pos_ + 1);
    if (end == std::string_view::npos) {
      fail("unterminated value of attribute \"" + attribute.name + "\"");
    }
    const std::string_view raw = text_.substr(pos_ + 1, end - pos_ - 1);
    if (raw.find('<') != std::string_view::npos) {
      fail("'<' in the value of attribute \"" + attribute.name + "\"");
    }
    appendDecoded(raw, attribute.value, true);
    pos_ = end + 1;
    if (event_.attribute(attribute.name) != nullptr) {
      fail("duplicate attribute \"" + attribute.name + "\" in <" + event_.name + ">");
    }
    event_.attributes.push_back(std::move(attribute));
  }
  if (open_.empty() && root_seen_) fail("a second root element <" + event_.name + ">");
  root_seen_ = true;
  if (++elements_ > limits_.max_elements) {
    fail("more than " + std::to_string(limits_.max_elements) + " elements");
  }
  if (static_cast<int>(open_.size()) >= limits_.max_depth) {
    fail("elements nested more than " + std::to_string(limits_.max_depth) + " deep");
  }
  open_.push_back({event_.name, event_.line});
}

void XmlReader::readEndTag() {
  pos_ += 2;  // </
  const std::string_view name = readName();
  skipWhitespace();
  if (pos_ >= text_.size() || text_[pos_] != '>')
    fail("unterminated end tag </" + std::string(name) + ">");
  ++pos_;
  if (open_.empty()) fail("end tag </" + std::string(name) + "> without a start tag");
  if (open_.back().name != name) {
    fail("end tag </" + std::string(name) + "> does not match <" + open_.back().name +
         "> opened on line " + std::to_string(open_.back().line));
  }
  event_.kind = XmlEvent::Kind::kEndElement;
  event_.name.assign(name);
  open_.pop_back();
}

const XmlEvent& XmlReader::next() {
  if (pending_end_) {
    pending_end_ = false;
    event_.kind = XmlEvent::Kind::kEndElement;
    open_.pop_back();
    return event_;
  }
  for (;;) {
    advanceLine(pos_);
    event_.line = line_;
    if (pos_ >= text_.size()) {
      if (!open_.empty()) {
        fail("unclosed element <" + open_.back().name + "> opened on line " +
             std::to_string(open_.back().line));
      }
      if (!root_seen_) fail("not an XML document: no root element");
      event_.kind = XmlEvent::Kind::kEndOfDocument;
      return event_;
    }
    if (text_[pos_] != '<') {
      const std::size_t end = std::min(text_.find('<', pos_), text_.size());
      const std::string_view raw = text_.substr(pos_, end - pos_);
      if (open_.empty()) {
        if (!std::all_of(raw.begin(), raw.end(), isSpace)) {
          fail(root_seen_
                   ? "text after the root element"
                   : "not an XML document: text before the root element (\"" + shown(raw) + "\")");
        }
        pos_ = end;
        continue;
      }
      event_.kind = XmlEvent::Kind::kText;
      event_.text.clear();
      appendDecoded(raw, event_.text, false);
      pos_ = end;
      return event_;
    }
    if (startsWith("<!--")) {
      pos_ += 4;
      skipPast("-->", "comment");
    } else if (startsWith("<![CDATA[")) {
      if (open_.empty()) fail("CDATA outside the root element");
      const std::size_t start = pos_ + 9;
      pos_ = start;
      skipPast("]]>", "CDATA section");
      event_.kind = XmlEvent::Kind::kText;
      event_.text.assign(text_.substr(start, pos_ - 3 - start));
      return event_;
    } else if (startsWith("<!DOCTYPE")) {
      if (root_seen_) fail("DOCTYPE after the root element");
      readDoctype();
    } else if (startsWith("<?")) {
      pos_ += 2;
      skipPast("?>", "processing instruction");
    } else if (startsWith("</")) {
      readEndTag();
      return event_;
    } else if (startsWith("<!")) {
      fail("unexpected markup \"" + shown(text_.substr(pos_)) + "\"");
    } else {
      readStartTag();
      return event_;
    }
  }
}

}  // namespace mannequin::sketch::detail
