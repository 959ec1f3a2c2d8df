// Malformed SVG and JSON give InputError with a message saying what is
// wrong: never a crash, a hang or a silently wrong sketch.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <random>
#include <string>

#include "mannequin/core/error.h"
#include "mannequin/sketch/sketch_json.h"
#include "mannequin/sketch/svg.h"

namespace mannequin::sketch {
namespace {

struct BadInput {
  const char* name;
  std::string text;
  const char* message;  // a part of the expected message
};

std::string svgWith(const std::string& content) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"100\">" + content +
         "</svg>";
}

std::string nested(int depth) {
  std::string s = "<svg>";
  for (int i = 0; i < depth; ++i) s += "<g>";
  for (int i = 0; i < depth; ++i) s += "</g>";
  return s + "</svg>";
}

std::string longPath(int commands) {
  std::string d = "M 0 0";
  d.reserve(commands * 8);
  for (int i = 0; i < commands; ++i) d += i % 2 ? " L 1 1" : " L 2 0";
  return svgWith("<path stroke=\"black\" d=\"" + d + "\"/>");
}

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(BadSvg, EachGivesAClearInputError) {
  const std::vector<BadInput> cases = {
      {"empty", "", "no root element"},
      {"not xml", "hello, world", "not an XML document"},
      {"html root", "<html><body/></html>", "not an SVG document"},
      {"unclosed root", "<svg><path stroke='black' d='M0 0 L1 1'/>", "unclosed element <svg>"},
      {"mismatched tag", "<svg><g></svg>", "does not match <g>"},
      {"unterminated tag", "<svg><path d='M0 0", "unterminated"},
      {"unquoted attribute", "<svg width=100></svg>", "must be in quotes"},
      {"duplicate attribute", "<svg width='1' width='2'></svg>", "duplicate attribute"},
      {"two roots", "<svg></svg><svg></svg>", "second root"},
      {"unknown entity", svgWith("<path stroke='black' d='M0 0 L &foo; 1'/>"),
       "unknown entity &foo;"},
      {"bare ampersand", svgWith("<g id='a & b'/>"), "bare '&'"},
      {"unterminated comment", "<svg><!-- no end", "unterminated comment"},
      {"nesting too deep", nested(100000), "nested more than 256 deep"},
      {"bad number", svgWith("<path stroke='black' d='M 0 0 L 1 x'/>"), "expected a number"},
      {"NaN", svgWith("<path stroke='black' d='M 0 0 L NaN 0'/>"), "expected a number"},
      {"number overflow", svgWith("<path stroke='black' d='M 0 0 L 1e400 0'/>"), "out of range"},
      {"huge coordinate",
       svgWith("<g transform='scale(1e300)'><path stroke='black' d='M 0 0 L 1e10 0'/></g>"),
       "beyond +-1e9"},
      {"path without moveto", svgWith("<path stroke='black' d='L 0 0 10 10'/>"),
       "must begin with M"},
      {"unknown command", svgWith("<path stroke='black' d='M 0 0 X 1 1'/>"), "unknown command 'X'"},
      {"missing coordinate", svgWith("<path stroke='black' d='M 0 0 L 1'/>"), "expected a number"},
      {"numbers after Z", svgWith("<path stroke='black' d='M 0 0 L 1 1 Z 5 5'/>"),
       "expected a command"},
      {"bad arc flag", svgWith("<path stroke='black' d='M 0 0 A 5 5 0 2 0 1 1'/>"), "arc flag"},
      {"path of 10^6 commands", longPath(1000000), "more than 500000 nodes"},
      {"odd points", svgWith("<polyline stroke='black' points='0 0 10'/>"), "odd number"},
      {"bad transform", svgWith("<g transform='rotate(abc)'/>"), "expected a number"},
      {"unknown transform", svgWith("<g transform='spin(10)'/>"), "unknown transform \"spin\""},
      {"transform arity", svgWith("<g transform='matrix(1 2 3)'/>"), "takes 6"},
      {"bad viewBox", "<svg viewBox='0 0 -1 5'></svg>", "must be positive"},
      {"negative radius", svgWith("<circle stroke='black' r='-3'/>"), "must not be negative"},
      {"negative stroke width", svgWith("<path stroke='black' stroke-width='-2' d='M0 0 L1 1'/>"),
       "must not be negative"},
      {"unsupported unit", svgWith("<rect stroke='black' width='3em' height='2'/>"),
       "unsupported unit"},
      {"unknown part", svgWith("<path stroke='black' data-part='tail' d='M0 0 L1 1'/>"),
       "not a body part"},
      {"unknown line type", svgWith("<path stroke='black' data-line-type='wiggle' d='M0 0 L1 1'/>"),
       "not a line type"},
      {"visibility count", svgWith("<path stroke='black' data-visible='1 0' d='M0 0 L1 1 L2 2'/>"),
       "has 2 values but the shape has 3 nodes"},
      {"bad joint", svgWith("<path stroke='black' data-joint='40' d='M0 0 L1 1'/>"), "joint index"},
  };
  for (const BadInput& c : cases) {
    const std::string message = messageOf([&] { readSvg(c.text); });
    EXPECT_NE(message.find(c.message), std::string::npos)
        << c.name << ": got \"" << message << "\", expected it to contain \"" << c.message << "\"";
    EXPECT_TRUE(message.starts_with("SVG")) << c.name << ": " << message;
  }
}

TEST(BadSvg, ErrorsNameTheLine) {
  const std::string message =
      messageOf([] { readSvg("<svg>\n<g>\n<path stroke='black' d='M 0 0 L q'/>\n</g></svg>"); });
  EXPECT_NE(message.find("line 3"), std::string::npos) << message;
}

TEST(BadSvg, EntityExpansionIsBounded) {
  std::string text = "<!DOCTYPE svg [<!ENTITY a \"" + std::string(1000, 'x') + "\">]><svg id=\"";
  for (int i = 0; i < 10000; ++i) text += "&a;";
  text += "\"/>";
  SvgReadOptions options;
  options.max_bytes = 1 << 20;
  EXPECT_NE(messageOf([&] { readSvg(text, options); }).find("expan"), std::string::npos);
}

TEST(BadSvg, OverLargeInputIsRefused) {
  SvgReadOptions options;
  options.max_bytes = 100;
  EXPECT_NE(
      messageOf([&] { readSvg(svgWith(std::string(200, ' ')), options); }).find("larger than"),
      std::string::npos);
}

// Every prefix of a real file, and the file with bytes overwritten, either
// reads or throws InputError (run under ASan/UBSan by make test-asan).
TEST(BadSvg, TruncatedAndCorruptedFilesNeverCrash) {
  std::ifstream in(MANNEQUIN_SOURCE_DIR "/tests/sketch/data/illustrator_figure.svg");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(text.size(), 500u);
  int read = 0, refused = 0;
  auto attempt = [&](const std::string& input) {
    try {
      readSvg(input);
      ++read;
    } catch (const InputError&) {
      ++refused;
    }
  };
  for (size_t n = 0; n < text.size(); ++n) attempt(text.substr(0, n));
  std::mt19937 rng(5);
  const std::string alphabet = "<>/=\"'&;#x0123456789.-eE MLCAZ[]!?";
  for (int trial = 0; trial < 2000; ++trial) {
    std::string corrupted = text;
    for (int k = 0; k < 3; ++k)
      corrupted[rng() % corrupted.size()] = alphabet[rng() % alphabet.size()];
    attempt(corrupted);
  }
  EXPECT_EQ(read + refused, static_cast<int>(text.size()) + 2000);
  EXPECT_GT(refused, static_cast<int>(text.size()) - 5);  // a prefix is not a whole document
  EXPECT_GT(read, 0);
}

TEST(BadJson, EachGivesAClearInputError) {
  const std::vector<BadInput> cases = {
      {"not json", "{width: 1}", "not valid JSON"},
      {"truncated", R"({"width": 1, "height": 1, "strokes": [)", "not valid JSON"},
      {"not an object", "[1, 2]", "must be a JSON object"},
      {"missing width", R"({"height": 1, "strokes": []})", "missing \"width\""},
      {"missing strokes", R"({"width": 1, "height": 1})", "missing \"strokes\""},
      {"width not a number", R"({"width": "wide", "height": 1, "strokes": []})",
       "width must be a number"},
      {"negative height", R"({"width": 1, "height": -4, "strokes": []})",
       "height must be positive"},
      {"strokes not an array", R"({"width": 1, "height": 1, "strokes": {}})", "must be an array"},
      {"stroke without points", R"({"width": 1, "height": 1, "strokes": [{}]})",
       "has no \"points\""},
      {"empty points", R"({"width": 1, "height": 1, "strokes": [{"points": []}]})",
       "points is empty"},
      {"non-numeric point", R"({"width": 1, "height": 1, "strokes": [{"points": [["a", 1]]}]})",
       "points[0][0] must be a number"},
      {"point of three", R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2, 3]]}]})",
       "must be a pair"},
      {"infinite number", R"({"width": 1, "height": 1, "strokes": [{"points": [[1e400, 2]]}]})",
       "overflow"},
      {"pressure length",
       R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "pressure": [0.5, 1]}]})",
       "pressure has 2 values but the stroke has 1 points"},
      {"pressure range",
       R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "pressure": [1.5]}]})",
       "pressure must be in [0, 1]"},
      {"time length", R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "t": []}]})",
       "t has 0 values"},
      {"visible type",
       R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "visible": ["yes"]}]})",
       "must be true or false"},
      {"unknown part",
       R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "part": "wing"}]})",
       "not a body part"},
      {"unknown line type",
       R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "line_type": "x"}]})",
       "not a line type"},
      {"joint out of range",
       R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]], "joint": 99}]})",
       "out of range"},
      {"deep nesting", std::string(100000, '[') + std::string(100000, ']'), "nested more than"},
  };
  for (const BadInput& c : cases) {
    const std::string message = messageOf([&] { readSketchJson(c.text, "input.json"); });
    EXPECT_NE(message.find(c.message), std::string::npos)
        << c.name << ": got \"" << message << "\", expected it to contain \"" << c.message << "\"";
    EXPECT_TRUE(message.starts_with("input.json")) << c.name << ": " << message;
  }
}

TEST(BadJson, StrokeIndexIsNamed) {
  const std::string message = messageOf([] {
    readSketchJson(
        R"({"width": 1, "height": 1, "strokes": [{"points": [[1, 2]]}, {"points": [[1, null]]}]})");
  });
  EXPECT_NE(message.find("strokes[1].points[0][1]"), std::string::npos) << message;
}

}  // namespace
}  // namespace mannequin::sketch
