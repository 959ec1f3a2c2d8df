// Tracing a raster drawing into strokes: a PNG scan or a JPEG phone photo
// of a pen sketch becomes a Sketch that the rest of the pipeline reads like
// an SVG.
//
// The pipeline, each step small and well known:
//
//   1. decode: PNG through Cairo (RGB, RGBA with transparent = paper, grey,
//      palette), JPEG through libjpeg-turbo (RGB or grey; turned upright by
//      its EXIF orientation, read with libexif); an image whose longer side
//      exceeds max_working_size is area-downscaled to that size first, so
//      tracing costs the same for any size; decoding does not (a 4000 x 3000
//      JPEG about 0.23 s, shrunk inside the decoder, the same page as PNG
//      about 0.56 s; docs/benchmarks.md); coordinates are mapped back at the
//      end;
//   2. luminance L = 0.2126 R + 0.7152 G + 0.0722 B (sRGB-encoded, 0 black
//      .. 1 white);
//   3. binarise (ThresholdMode): by default the paper's brightness B(x) is
//      estimated per block (a high percentile, which ignores the ink) and
//      interpolated, the image is divided by it, d = 1 - L / B ("how much
//      darker than the paper here"), which removes uneven lighting, and d is
//      thresholded by Otsu's method with hysteresis;
//   4. remove specks (ink components smaller than min_speck_size) and fill
//      pinholes (paper components smaller than min_speck_size inside ink);
//   5. thin to an 8-connected one-pixel skeleton: peel simple pixels (whose
//      removal changes no connectivity) from the N, S, E and W sides in
//      turn, as Zhang-Suen does, but re-checking each one as it goes, so a
//      line two pixels thick on the diagonal is not erased;
//   6. trace the skeleton into a graph: junction clusters and free ends are
//      nodes, the pixel runs between them are edges; junctions joined by an
//      edge shorter than about a pen width are one node (a crossing), and
//      spurs (edges to a free end shorter than spur_length pen widths) are
//      dropped;
//   7. at each node, pair the incident edges by direction continuity
//      (smallest bend first, up to join_angle_deg): a paired edge continues
//      through the node, so a line crossing another stays one stroke and an
//      outline that runs into an end-cap ellipse goes on around it;
//   8. smooth the pixel-centre chains (removes the pixel staircase) and
//      simplify them (Douglas-Peucker, simplify_tolerance).
//
// Output: strokes in the input image's own pixels (origin at the top-left
// corner of the image, y down, pixel (r, c) covering [c, c+1] x [r, r+1]),
// canvas = the image's width x height, every stroke's width the measured pen
// width, labels unknown. A closed loop repeats its first node at the end.
//
// Errors are InputError naming the source: neither PNG nor JPEG, a file
// that can't be decoded (damaged, cut short, CMYK), an image too large, no
// ink found (a blank page), an image too dark to have light paper (a dark
// photo, a negative, a board), or ink nearly everywhere.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mannequin/sketch/raster.h"
#include "mannequin/sketch/stroke.h"

namespace mannequin::sketch {

enum class ThresholdMode {
  // Divide by the estimated paper brightness, then Otsu with hysteresis
  // (the default; for scans and for photos with uneven lighting).
  kBackground,
  // Sauvola's local threshold T = m (1 + k (s / R - 1)) on L, with m and s
  // the local mean and standard deviation over a window, R = 0.5.
  kSauvola,
  // One global Otsu threshold on L (clean scans and renderings).
  kOtsu,
  // Ink where L < fixed_threshold.
  kFixed,
};

// "background", "sauvola", "otsu", "fixed".
std::string_view thresholdModeName(ThresholdMode mode);

// Lengths are in working-image pixels: the input's own pixels for an image
// whose longer side is at most max_working_size, else those of the
// downscaled copy.
struct TraceOptions {
  ThresholdMode threshold = ThresholdMode::kBackground;
  double fixed_threshold = 0.5;  // kFixed: luminance below which a pixel is ink; (0, 1)
  double sauvola_k = 0.2;        // kSauvola: sensitivity; (0, 1)
  // Window of the paper-brightness estimate (kBackground, block size) and of
  // kSauvola, as a fraction of the working image's longer side; 0.01 .. 0.5.
  double window = 0.04;
  // kBackground: a pixel is ink if d >= t (Otsu's threshold, at least
  // min_contrast and 5 sigma of the paper's noise), or d >= weak_ratio * t
  // (and 3 sigma) and connected to such a pixel.
  // 1 turns hysteresis off; (0, 1].
  double weak_ratio = 0.6;
  // The least darkness (1 - L / paper) that can count as ink; keeps sensor
  // noise on a blank page from being read as lines; (0, 1).
  double min_contrast = 0.12;
  int max_working_size = 1600;  // px, longer side; larger inputs are downscaled; 64 .. 8192
  // Ink components whose bounding box is smaller than this on both sides
  // are dust and are removed; paper holes as small inside ink are filled.
  double min_speck_size = 5.0;  // px, >= 0
  // Branches ending free that are shorter than this many pen widths (and
  // at least 3 px) are thinning artefacts or jitter and are dropped; >= 0.
  double spur_length = 2.0;
  // Strokes on their own (not ending at a junction) shorter than this are
  // dropped: what is left of a speck; >= 0.
  double min_stroke_length = 6.0;  // px
  // Two edges meeting at a junction continue as one stroke if one bends off
  // the other's direction by less than this; 0 .. 90.
  double join_angle_deg = 50.0;
  // Douglas-Peucker tolerance after smoothing; sub-pixel; 0 .. 10.
  double simplify_tolerance = 0.5;  // px
  // The largest input accepted, in pixels (width x height), before decoding.
  double max_input_pixels = 64e6;

  bool IsValid(std::string* why) const;
};

// What tracing found, for diagnostics and tests.
struct TraceInfo {
  int width = 0, height = 0;                  // input image, px
  int working_width = 0, working_height = 0;  // after downscaling, px
  double scale = 1.0;                         // input px per working px (>= 1)
  double threshold = 0.0;     // the threshold used (on d for kBackground, on L otherwise)
  double ink_fraction = 0.0;  // ink pixels / all pixels, after speck removal
  double pen_width = 0.0;     // estimated line width, working px
  int skeleton_pixels = 0;
  int junctions = 0;  // graph nodes of degree >= 3
  int spurs_removed = 0;
};

// An ink image at the working size and the size of the image it came from.
struct WorkingImage {
  RasterImage ink;  // working size; 0 paper .. 1 ink (1 - L), row-major, row 0 at the top
  int source_width = 0, source_height = 0;  // the input's size, px
  // Input px per working px along x and y (1 when not downscaled).
  double scaleX() const { return double(source_width) / ink.width; }
  double scaleY() const { return double(source_height) / ink.height; }
};

// Decodes a PNG (transparent pixels as paper) and area-downscales it to the
// working size if its longer side exceeds options.max_working_size. Throws
// InputError naming `source`: not a PNG, can't be decoded, too large.
WorkingImage decodePngInk(std::span<const std::byte> png, const TraceOptions& options = {},
                          std::string_view source = "PNG");
// The same downscaling for an ink image (0 paper .. 1 ink) made otherwise.
WorkingImage workingImage(const RasterImage& ink, const TraceOptions& options = {});

// The whole pipeline on an ink image; coordinates are the source image's
// pixels. Throws InputError naming `source` (blank page, ink everywhere,
// invalid options).
Sketch traceInk(const WorkingImage& image, const TraceOptions& options = {},
                std::string_view source = "image", TraceInfo* info = nullptr);
Sketch traceInk(const RasterImage& ink, const TraceOptions& options = {},
                std::string_view source = "image", TraceInfo* info = nullptr);

// Decode + trace; coordinates in the PNG's own pixels, canvas its size.
Sketch tracePng(std::span<const std::byte> png, const TraceOptions& options = {},
                std::string_view source = "PNG", TraceInfo* info = nullptr);

// Decodes a JPEG (RGB or grey) and turns it upright by its EXIF orientation
// tag, then downscales as decodePngInk. Coordinates (and source_width,
// source_height) are those of the upright photo, as a viewer shows it.
// Throws InputError naming `source`: not a JPEG, damaged or cut short,
// CMYK, too large.
WorkingImage decodeJpegInk(std::span<const std::byte> jpeg, const TraceOptions& options = {},
                           std::string_view source = "JPEG");

// The image as shown upright for an EXIF orientation (1 .. 8; 1 as
// stored, 6 stored turned a quarter anticlockwise, so shown turned a
// quarter clockwise). Throws InputError for another value.
RasterImage orientUpright(const RasterImage& stored, int orientation);

// Decode (PNG or JPEG, by content) + trace; coordinates in the image's own
// pixels (upright), canvas its size.
Sketch traceImage(std::span<const std::byte> image, const TraceOptions& options = {},
                  std::string_view source = "image", TraceInfo* info = nullptr);
// Reads the file (at most 256 MiB) and traces it as traceImage; errors name
// the file.
Sketch traceImageFile(const std::filesystem::path& path, const TraceOptions& options = {},
                      TraceInfo* info = nullptr);

// True if the bytes start with the 8-byte PNG signature.
bool looksLikePng(std::span<const std::byte> data);
// True if the bytes start with a JPEG's start-of-image marker (FF D8 FF).
bool looksLikeJpeg(std::span<const std::byte> data);

// The binary image after thresholding and speck removal (1 ink, 0 paper),
// and its skeleton, both working size: the intermediate steps, for pictures
// and tests. Same errors as traceInk.
struct TraceStages {
  int width = 0, height = 0;
  std::vector<unsigned char> ink;       // height x width, row-major, 0/1
  std::vector<unsigned char> skeleton;  // height x width, row-major, 0/1
};
TraceStages traceStages(const WorkingImage& image, const TraceOptions& options = {},
                        std::string_view source = "image");

}  // namespace mannequin::sketch
