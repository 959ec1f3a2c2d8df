// Sketch JSON parsing (sketch::readSketchJson), and the normalisation and
// raster every accepted sketch goes through before the network.
#include "fuzz_target.h"

#include "mannequin/core/error.h"
#include "mannequin/sketch/raster.h"
#include "mannequin/sketch/sketch_json.h"

using namespace mannequin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sketch::Sketch drawn;
  try {
    drawn = sketch::readSketchJson(fuzz::asText(data, size), "fuzz input");
  } catch (const InputError&) {
    return 0;
  }
  try {
    sketch::validateSketch(drawn, "read sketch JSON");
  } catch (const InputError&) {
    fuzz::broken("readSketchJson returned a sketch that breaks the sketch invariants");
  }
  // Written and read back, the sketch is the same node for node (the web
  // app's session files and study logs depend on it).
  const sketch::Sketch again = sketch::readSketchJson(sketch::writeSketchJson(drawn), "written sketch");
  fuzz::expect(again.strokes.size() == drawn.strokes.size(), "sketch JSON round trip changed the strokes");
  for (std::size_t s = 0; s < drawn.strokes.size(); ++s) {
    fuzz::expect(again.strokes[s].points == drawn.strokes[s].points, "sketch JSON round trip moved a node");
  }
  // The interpreter's first step. A sketch whose every node is hidden is
  // refused with InputError; anything else draws, inside the raster.
  static sketch::Rasterizer rasterizer(sketch::RasterOptions{.size = 64});
  sketch::RasterImage image;
  try {
    rasterizer.rasterize(drawn, image);
  } catch (const InputError&) {
    return 0;
  }
  for (const float p : image.pixels) fuzz::expect(p >= 0.0f && p <= 1.0f, "a raster pixel outside [0, 1]");
  return 0;
}
