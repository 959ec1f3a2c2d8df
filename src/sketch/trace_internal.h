// Internal to the tracer: the binary-image steps (trace_image.cpp) that the
// graph tracing (trace.cpp) builds on.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "mannequin/sketch/trace.h"

namespace mannequin::sketch::trace_detail {

// A binary image with a one-pixel border of paper around it, so that the
// eight neighbours of any image pixel are inside the buffer and loops need
// no bounds checks. Image pixel (x, y) is bits[index(x, y)].
struct PaddedBitmap {
  int width = 0, height = 0;       // the image, without the border
  std::vector<std::uint8_t> bits;  // (height + 2) x (width + 2), row-major; 1 ink, 0 paper

  PaddedBitmap() = default;
  PaddedBitmap(int w, int h) : width(w), height(h), bits(std::size_t(w + 2) * (h + 2), 0) {}
  int stride() const { return width + 2; }
  int index(int x, int y) const { return (y + 1) * stride() + x + 1; }
  int xOf(int i) const { return i % stride() - 1; }
  int yOf(int i) const { return i / stride() - 1; }
  // Offsets of the 8 neighbours in the order N, NE, E, SE, S, SW, W, NW.
  std::array<int, 8> neighbourOffsets() const {
    const int s = stride();
    return {-s, -s + 1, 1, s + 1, s, s - 1, -1, -s - 1};
  }
  long count() const;
};

// Thresholds the ink image (working size) by options.threshold. Returns
// the threshold used (on d = 1 - L / paper for kBackground, on L
// otherwise). Throws InputError naming `source` if the image is nearly
// black (no paper to find) or, for the global modes, has no contrast.
double binarize(const RasterImage& ink, const TraceOptions& options, std::string_view source,
                PaddedBitmap& out);

// Clears 8-connected ink components whose bounding box is smaller than
// `min_size` on both sides; returns how many.
int removeSpecks(PaddedBitmap& image, double min_size);
// Fills 4-connected paper components not touching the image border whose
// bounding box is smaller than `min_size` on both sides (pinholes in ink,
// which would thin to tiny loops).
void fillPinholes(PaddedBitmap& image, double min_size);

// Thins ink to an 8-connected skeleton one pixel wide that keeps the
// topology: directional peeling of simple pixels, as Zhang-Suen's
// sub-iterations, each removal re-checked so no line can vanish.
void thinToSkeleton(PaddedBitmap& image);

}  // namespace mannequin::sketch::trace_detail
