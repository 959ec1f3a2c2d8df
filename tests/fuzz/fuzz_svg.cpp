// SVG parsing (sketch::readSvg): any bytes either read as a sketch that
// satisfies the sketch invariants and survives being written and read back,
// or are refused with InputError.
#include "fuzz_target.h"

#include "mannequin/core/error.h"
#include "mannequin/sketch/svg.h"

using namespace mannequin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sketch::Sketch drawn;
  try {
    drawn = sketch::readSvg(fuzz::asText(data, size));
  } catch (const InputError&) {
    return 0;  // refused, as bad input should be
  }
  try {
    sketch::validateSketch(drawn, "read SVG");
  } catch (const InputError&) {
    fuzz::broken("readSvg returned a sketch that breaks the sketch invariants");
  }
  // What the reader accepts the writer can save and the reader read again
  // (the editor's save / open cycle), stroke for stroke.
  const sketch::Sketch again = sketch::readSvg(sketch::writeSvg(drawn));
  fuzz::expect(again.strokes.size() == drawn.strokes.size(), "writeSvg then readSvg changed the number of strokes");
  return 0;
}
