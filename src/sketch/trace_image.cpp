// The raster half of the tracer: PNG decoding and downscaling (Cairo),
// binarisation, speck removal and thinning.
#include <cairo.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mannequin/core/error.h"
#include "trace_internal.h"

namespace mannequin::sketch {

using trace_detail::PaddedBitmap;

namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

std::string str(std::string_view s) {
  return std::string(s);
}

std::uint32_t readBigEndian32(std::span<const std::byte> data, std::size_t at) {
  return (std::uint32_t(data[at]) << 24) | (std::uint32_t(data[at + 1]) << 16) |
         (std::uint32_t(data[at + 2]) << 8) | std::uint32_t(data[at + 3]);
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;

struct PngStream {
  std::span<const std::byte> data;
  std::size_t at = 0;
};

cairo_status_t readPngBytes(void* closure, unsigned char* out, unsigned int length) {
  auto* stream = static_cast<PngStream*>(closure);
  if (stream->data.size() - stream->at < length) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(out, stream->data.data() + stream->at, length);
  stream->at += length;
  return CAIRO_STATUS_SUCCESS;
}

// Paints `source` (any Cairo format, `width` x `height`) over white paper
// into an RGB24 surface of the working size, area-averaging when it
// shrinks (CAIRO_FILTER_GOOD is a box filter when downscaling), and turns
// it into ink = 1 - luminance. Transparent pixels become paper this way.
WorkingImage paintToWorking(cairo_surface_t* source, int width, int height,
                            const TraceOptions& options) {
  const int longest = std::max(width, height);
  const double shrink =
      longest > options.max_working_size ? double(options.max_working_size) / longest : 1.0;
  const int ww = std::max(1, int(std::lround(width * shrink)));
  const int wh = std::max(1, int(std::lround(height * shrink)));

  SurfacePtr target(cairo_image_surface_create(CAIRO_FORMAT_RGB24, ww, wh));
  if (cairo_surface_status(target.get()) != CAIRO_STATUS_SUCCESS) {
    throw InputError("cannot make a " + std::to_string(ww) + " x " + std::to_string(wh) +
                     " working image");
  }
  cairo_t* cr = cairo_create(target.get());
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_scale(cr, double(ww) / width, double(wh) / height);
  cairo_set_source_surface(cr, source, 0, 0);
  cairo_pattern_t* pattern = cairo_get_source(cr);
  cairo_pattern_set_filter(pattern,
                           ww == width && wh == height ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  // Pad, not transparent, beyond the edges: a dark border stays dark.
  cairo_pattern_set_extend(pattern, CAIRO_EXTEND_PAD);
  cairo_paint(cr);
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw InputError(std::string("cannot draw the working image (") +
                     cairo_status_to_string(status) + ")");
  }
  cairo_surface_flush(target.get());

  WorkingImage out;
  out.source_width = width;
  out.source_height = height;
  out.ink.width = ww;
  out.ink.height = wh;
  out.ink.pixels.resize(std::size_t(ww) * wh);
  const unsigned char* data = cairo_image_surface_get_data(target.get());
  const int stride = cairo_image_surface_get_stride(target.get());
  for (int y = 0; y < wh; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + std::size_t(y) * stride);
    float* dst = out.ink.pixels.data() + std::size_t(y) * ww;
    for (int x = 0; x < ww; ++x) {
      const std::uint32_t p = row[x];
      // Rec. 709 luma of the sRGB-encoded values: what "dark" looks like.
      const float luma = (0.2126f * float((p >> 16) & 0xFF) + 0.7152f * float((p >> 8) & 0xFF) +
                          0.0722f * float(p & 0xFF)) /
                         255.0f;
      dst[x] = 1.0f - luma;
    }
  }
  return out;
}

// Otsu's threshold of a 256-bin histogram over [0, 1]: the cut that
// maximises the between-class variance w0 w1 (mu0 - mu1)^2. Returns the
// upper edge of the last bin of the lower class, in [0, 1].
double otsuThreshold(const std::array<double, 256>& histogram) {
  double total = 0, sum = 0;
  for (int i = 0; i < 256; ++i) {
    total += histogram[i];
    sum += i * histogram[i];
  }
  double w0 = 0, sum0 = 0, best = -1;
  int best_bin = 127;
  for (int i = 0; i < 255; ++i) {
    w0 += histogram[i];
    sum0 += i * histogram[i];
    const double w1 = total - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double mu0 = sum0 / w0, mu1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (mu0 - mu1) * (mu0 - mu1);
    if (between > best) {
      best = between;
      best_bin = i;
    }
  }
  return (best_bin + 1) / 256.0;
}

int bin256(float v) {
  return std::clamp(int(v * 256.0f), 0, 255);
}

// The value below which `fraction` of a histogram's mass lies, over [0, 1].
double percentile(const std::array<double, 256>& histogram, double fraction) {
  double total = 0;
  for (double h : histogram) total += h;
  double cumulative = 0;
  for (int i = 0; i < 256; ++i) {
    cumulative += histogram[i];
    if (cumulative >= fraction * total) return (i + 0.5) / 256.0;
  }
  return 1.0;
}

// Luminance L = 1 - ink, the image the thresholds look at.
std::vector<float> luminance(const RasterImage& ink) {
  std::vector<float> l(ink.pixels.size());
  for (std::size_t i = 0; i < l.size(); ++i) l[i] = std::clamp(1.0f - ink.pixels[i], 0.0f, 1.0f);
  return l;
}

// In place, a separable [1 2 1] / 4 blur, edges clamped: takes the edge off
// sensor noise without losing a one-pixel line (its peak halves at most).
void blur121(std::vector<float>& v, int w, int h) {
  std::vector<float> tmp(v.size());
  for (int y = 0; y < h; ++y) {
    const float* r = v.data() + std::size_t(y) * w;
    float* t = tmp.data() + std::size_t(y) * w;
    for (int x = 0; x < w; ++x) {
      t[x] = 0.25f * (r[std::max(x - 1, 0)] + 2 * r[x] + r[std::min(x + 1, w - 1)]);
    }
  }
  for (int y = 0; y < h; ++y) {
    const float* up = tmp.data() + std::size_t(std::max(y - 1, 0)) * w;
    const float* mid = tmp.data() + std::size_t(y) * w;
    const float* down = tmp.data() + std::size_t(std::min(y + 1, h - 1)) * w;
    float* out = v.data() + std::size_t(y) * w;
    for (int x = 0; x < w; ++x) out[x] = 0.25f * (up[x] + 2 * mid[x] + down[x]);
  }
}

// The paper's brightness at every pixel. The image is cut into blocks about
// `block` px wide; in each, the 60th percentile of L is the paper: ink is
// darker, and while it covers less than a fifth of a block this is about
// the median of the paper's own pixels, so noise does not bias it (a high
// percentile would, and make all paper look a little dark). A block much
// darker than the median of its 3 x 3 neighbourhood (ink filled it) takes
// that median; the others are kept as they are, so a gradient stays
// exact up to the image's edges. Bilinear interpolation
// between block centres gives a smooth field that follows gradients and
// vignetting.
std::vector<float> paperBrightness(const std::vector<float>& l, int w, int h, int block) {
  const int nx = std::max(1, int(std::lround(double(w) / block)));
  const int ny = std::max(1, int(std::lround(double(h) / block)));
  std::vector<float> level(std::size_t(nx) * ny);
  std::array<double, 256> histogram;
  for (int by = 0; by < ny; ++by) {
    const int y0 = by * h / ny, y1 = (by + 1) * h / ny;
    for (int bx = 0; bx < nx; ++bx) {
      const int x0 = bx * w / nx, x1 = (bx + 1) * w / nx;
      histogram.fill(0);
      for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) histogram[bin256(l[std::size_t(y) * w + x])] += 1;
      }
      level[std::size_t(by) * nx + bx] = float(percentile(histogram, 0.6));
    }
  }
  std::vector<float> mended(level.size());
  for (int by = 0; by < ny; ++by) {
    for (int bx = 0; bx < nx; ++bx) {
      float around[9];
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = bx + dx, y = by + dy;
          if (x >= 0 && x < nx && y >= 0 && y < ny) around[n++] = level[std::size_t(y) * nx + x];
        }
      }
      std::nth_element(around, around + n / 2, around + n);
      const float own = level[std::size_t(by) * nx + bx];
      mended[std::size_t(by) * nx + bx] = own < around[n / 2] - 0.05f ? around[n / 2] : own;
    }
  }
  // Block centres are at (i + 0.5) w / n. Between them, bilinear; in the
  // half block along the image's edges, extrapolated along the same line,
  // so light that keeps falling towards a corner is followed there too.
  auto cell = [](double g, int n, int& i0, int& i1) {
    if (n == 1) {
      i0 = i1 = 0;
      return 0.0;
    }
    i0 = std::clamp(int(std::floor(g)), 0, n - 2);
    i1 = i0 + 1;
    return g - i0;  // < 0 or > 1 at the edges: extrapolation
  };
  std::vector<float> paper(std::size_t(w) * h);
  for (int y = 0; y < h; ++y) {
    int y0, y1;
    const float fy = float(cell((y + 0.5) * ny / h - 0.5, ny, y0, y1));
    for (int x = 0; x < w; ++x) {
      int x0, x1;
      const float fx = float(cell((x + 0.5) * nx / w - 0.5, nx, x0, x1));
      const float top =
          (1 - fx) * mended[std::size_t(y0) * nx + x0] + fx * mended[std::size_t(y0) * nx + x1];
      const float bottom =
          (1 - fx) * mended[std::size_t(y1) * nx + x0] + fx * mended[std::size_t(y1) * nx + x1];
      paper[std::size_t(y) * w + x] = std::clamp((1 - fy) * top + fy * bottom, 0.02f, 1.0f);
    }
  }
  return paper;
}

// The noise of d on the paper: per block of about `block` px, a robust
// standard deviation (1.4826 x the median absolute deviation from the
// median, which the ink, a minority of a block, hardly moves); then a high
// percentile of the blocks, as the noise is stronger where the light is
// weaker. d is in [-1, 1] here (paper a little brighter than its estimate
// is negative), so the noise is not cut in half at 0.
double noiseSigma(const std::vector<float>& d, int w, int h, int block) {
  const int nx = std::max(1, int(std::lround(double(w) / block)));
  const int ny = std::max(1, int(std::lround(double(h) / block)));
  constexpr int kBins = 512;
  std::vector<int> histogram(kBins);
  std::vector<float> values, sigmas;
  auto median = [&](const std::vector<float>& v, float lo, float hi) {
    std::fill(histogram.begin(), histogram.end(), 0);
    for (float x : v) histogram[std::clamp(int((x - lo) / (hi - lo) * kBins), 0, kBins - 1)] += 1;
    long seen = 0;
    for (int i = 0; i < kBins; ++i) {
      seen += histogram[i];
      if (2 * seen >= long(v.size())) return lo + (i + 0.5f) * (hi - lo) / kBins;
    }
    return hi;
  };
  for (int by = 0; by < ny; ++by) {
    for (int bx = 0; bx < nx; ++bx) {
      values.clear();
      for (int y = by * h / ny; y < (by + 1) * h / ny; ++y) {
        for (int x = bx * w / nx; x < (bx + 1) * w / nx; ++x)
          values.push_back(d[std::size_t(y) * w + x]);
      }
      if (values.empty()) continue;
      const float m = median(values, -1.0f, 1.0f);
      for (float& v : values) v = std::abs(v - m);
      sigmas.push_back(1.4826f * median(values, 0.0f, 0.25f));
    }
  }
  std::sort(sigmas.begin(), sigmas.end());
  return sigmas[std::min(sigmas.size() - 1, std::size_t(0.8 * sigmas.size()))];
}

// Ink where d >= strong, plus the pixels with d >= weak 8-connected to
// such a pixel (hysteresis: a line that fades keeps its faint parts, noise
// away from lines does not come in).
void hysteresis(const std::vector<float>& d, float strong, float weak, PaddedBitmap& out) {
  const int w = out.width, h = out.height;
  std::fill(out.bits.begin(), out.bits.end(), 0);
  std::vector<int> stack;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (d[std::size_t(y) * w + x] >= strong) {
        out.bits[out.index(x, y)] = 1;
        stack.push_back(out.index(x, y));
      }
    }
  }
  const auto offsets = out.neighbourOffsets();
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int o : offsets) {
      const int j = i + o;
      if (out.bits[j]) continue;
      const int x = out.xOf(j), y = out.yOf(j);
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      if (d[std::size_t(y) * w + x] >= weak) {
        out.bits[j] = 1;
        stack.push_back(j);
      }
    }
  }
}

// The global modes have no notion of "the paper here", so a blank or a
// flat image shows as two classes that differ by a hair: refuse those.
void requireContrast(const std::vector<float>& l, double threshold, double min_contrast,
                     std::string_view source) {
  double sum_ink = 0, sum_paper = 0;
  long n_ink = 0, n_paper = 0;
  for (float v : l) {
    if (v < threshold) {
      sum_ink += v;
      ++n_ink;
    } else {
      sum_paper += v;
      ++n_paper;
    }
  }
  if (n_paper == 0) return;  // all ink: the caller says so
  if (n_ink == 0 || sum_paper / n_paper - sum_ink / n_ink < min_contrast) {
    throw InputError(str(source) +
                     ": no ink found: the image looks blank (expected dark pen lines on light "
                     "paper)");
  }
}

// Labels one component from `seed` (pixels equal to `value`, 4- or
// 8-connected) into `pixels`, marking them in `seen`; returns its bounding
// box in image pixels and whether it touches the padding.
struct Component {
  int x0, y0, x1, y1;
  bool touches_border = false;
};
Component floodComponent(const PaddedBitmap& image, int seed, std::uint8_t value, bool eight,
                         std::vector<std::uint8_t>& seen, std::vector<int>& pixels) {
  const auto offsets = image.neighbourOffsets();
  Component c{image.width, image.height, -1, -1};
  pixels.clear();
  pixels.push_back(seed);
  seen[seed] = 1;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const int i = pixels[k];
    const int x = image.xOf(i), y = image.yOf(i);
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) {
      c.touches_border = true;
    } else {
      c.x0 = std::min(c.x0, x);
      c.y0 = std::min(c.y0, y);
      c.x1 = std::max(c.x1, x);
      c.y1 = std::max(c.y1, y);
    }
    for (int n = 0; n < 8; n += eight ? 1 : 2) {
      const int j = i + offsets[n];
      if (j < 0 || j >= int(image.bits.size()) || seen[j] || image.bits[j] != value) continue;
      // Stay within the padded buffer's rows: a step off the left or right
      // edge of the padding wraps to the next row.
      const int jx = image.xOf(j);
      if (std::abs(jx - x) > 1) continue;
      seen[j] = 1;
      pixels.push_back(j);
    }
  }
  return c;
}

bool smallerThan(const Component& c, double size) {
  return c.x1 - c.x0 + 1 < size && c.y1 - c.y0 + 1 < size;
}

}  // namespace

std::string_view thresholdModeName(ThresholdMode mode) {
  switch (mode) {
    case ThresholdMode::kBackground:
      return "background";
    case ThresholdMode::kSauvola:
      return "sauvola";
    case ThresholdMode::kOtsu:
      return "otsu";
    case ThresholdMode::kFixed:
      return "fixed";
  }
  return "background";
}

bool TraceOptions::IsValid(std::string* why) const {
  auto bad = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!(fixed_threshold > 0 && fixed_threshold < 1))
    return bad("fixed_threshold must be in (0, 1)");
  if (!(sauvola_k > 0 && sauvola_k < 1)) return bad("sauvola_k must be in (0, 1)");
  if (!in(window, 0.01, 0.5)) return bad("window must be in [0.01, 0.5] of the longer side");
  if (!(weak_ratio > 0 && weak_ratio <= 1)) return bad("weak_ratio must be in (0, 1]");
  if (!(min_contrast > 0 && min_contrast < 1)) return bad("min_contrast must be in (0, 1)");
  if (max_working_size < 64 || max_working_size > 8192) {
    return bad("max_working_size must be in 64..8192 pixels");
  }
  if (!in(min_speck_size, 0, 1e4)) return bad("min_speck_size must be in [0, 10000] pixels");
  if (!in(spur_length, 0, 100)) return bad("spur_length must be in [0, 100] pen widths");
  if (!in(min_stroke_length, 0, 1e5)) return bad("min_stroke_length must be in [0, 100000] pixels");
  if (!in(join_angle_deg, 0, 90)) return bad("join_angle_deg must be in [0, 90] degrees");
  if (!in(simplify_tolerance, 0, 10)) return bad("simplify_tolerance must be in [0, 10] pixels");
  if (!(max_input_pixels >= 1 && max_input_pixels <= 1e9)) {
    return bad("max_input_pixels must be in [1, 1e9]");
  }
  return true;
}

bool looksLikePng(std::span<const std::byte> data) {
  return data.size() >= 8 && std::memcmp(data.data(), kPngSignature, 8) == 0;
}

WorkingImage decodePngInk(std::span<const std::byte> png, const TraceOptions& options,
                          std::string_view source) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(str(source) + ": trace options: " + why);
  if (!looksLikePng(png)) throw InputError(str(source) + ": not a PNG file");
  // The header's size, checked before Cairo allocates the pixels: a few
  // bytes can claim a gigapixel image.
  if (png.size() < 24 || std::memcmp(png.data() + 12, "IHDR", 4) != 0) {
    throw InputError(str(source) + ": cannot decode the PNG: no image header");
  }
  const std::uint32_t w = readBigEndian32(png, 16), h = readBigEndian32(png, 20);
  if (w == 0 || h == 0) throw InputError(str(source) + ": cannot decode the PNG: zero size");
  if (double(w) * h > options.max_input_pixels || w > 32767 || h > 32767) {
    throw InputError(str(source) + ": the PNG is " + std::to_string(w) + " x " + std::to_string(h) +
                     " pixels, more than the limit (" +
                     std::to_string(std::lround(options.max_input_pixels / 1e6)) +
                     " megapixels, 32767 a side)");
  }
  PngStream stream{png, 0};
  SurfacePtr decoded(cairo_image_surface_create_from_png_stream(readPngBytes, &stream));
  const cairo_status_t status = cairo_surface_status(decoded.get());
  if (status != CAIRO_STATUS_SUCCESS) {
    // Cairo reports libpng's complaints (a bad checksum, missing data) as
    // "out of memory" or a read error; the size was checked above, so
    // those mean a damaged file.
    const bool damaged = status == CAIRO_STATUS_NO_MEMORY || status == CAIRO_STATUS_READ_ERROR ||
                         status == CAIRO_STATUS_PNG_ERROR;
    throw InputError(str(source) + ": cannot decode the PNG: " +
                     (damaged ? std::string("the file is damaged or cut short")
                              : std::string(cairo_status_to_string(status))));
  }
  try {
    return paintToWorking(decoded.get(), cairo_image_surface_get_width(decoded.get()),
                          cairo_image_surface_get_height(decoded.get()), options);
  } catch (const InputError& e) {
    throw InputError(str(source) + ": " + e.what());
  }
}

WorkingImage workingImage(const RasterImage& ink, const TraceOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("trace options: " + why);
  if (ink.width <= 0 || ink.height <= 0 ||
      ink.pixels.size() != std::size_t(ink.width) * ink.height) {
    throw InputError("the ink image is empty or its pixels don't match its size");
  }
  if (std::max(ink.width, ink.height) <= options.max_working_size) {
    WorkingImage out;
    out.ink = ink;
    out.source_width = ink.width;
    out.source_height = ink.height;
    return out;
  }
  // Through Cairo like a decoded PNG, so both take the same downscaling.
  SurfacePtr grey(cairo_image_surface_create(CAIRO_FORMAT_RGB24, ink.width, ink.height));
  if (cairo_surface_status(grey.get()) != CAIRO_STATUS_SUCCESS) {
    throw InputError("cannot make a surface for the ink image");
  }
  cairo_surface_flush(grey.get());
  unsigned char* data = cairo_image_surface_get_data(grey.get());
  const int stride = cairo_image_surface_get_stride(grey.get());
  for (int y = 0; y < ink.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * stride);
    for (int x = 0; x < ink.width; ++x) {
      const auto v =
          std::uint32_t(std::lround(255.0f * (1.0f - std::clamp(ink.at(y, x), 0.0f, 1.0f))));
      row[x] = (v << 16) | (v << 8) | v;
    }
  }
  cairo_surface_mark_dirty(grey.get());
  return paintToWorking(grey.get(), ink.width, ink.height, options);
}

namespace trace_detail {

long PaddedBitmap::count() const {
  return std::count(bits.begin(), bits.end(), std::uint8_t(1));
}

double binarize(const RasterImage& ink, const TraceOptions& options, std::string_view source,
                PaddedBitmap& out) {
  const int w = ink.width, h = ink.height;
  out = PaddedBitmap(w, h);
  std::vector<float> l = luminance(ink);

  std::array<double, 256> histogram{};
  for (float v : l) histogram[bin256(v)] += 1;
  // Most of a pen drawing's page is paper, so the median pixel is paper.
  // Below this, it is a photo taken in the dark, a negative or a board.
  if (percentile(histogram, 0.5) < 0.2) {
    throw InputError(str(source) +
                     ": the image is too dark: no light paper found (a dark photo, or light "
                     "lines on a dark board? expected dark pen lines on light paper)");
  }
  const int window = std::max(8, int(std::lround(options.window * std::max(w, h))));

  switch (options.threshold) {
    case ThresholdMode::kBackground: {
      const std::vector<float> paper = paperBrightness(l, w, h, window);
      std::vector<float> d(l.size());
      for (std::size_t i = 0; i < d.size(); ++i) {
        d[i] = std::clamp(1.0f - l[i] / std::max(paper[i], 0.02f), -1.0f, 1.0f);
      }
      blur121(d, w, h);
      std::array<double, 256> dh{};
      for (float v : d) dh[bin256(v)] += 1;
      // Above the paper's own noise, too: 5 sigma for a line, 3 sigma to
      // extend one, so a photo of a blank page finds nothing.
      const double sigma = noiseSigma(d, w, h, window);
      const double t = std::max({otsuThreshold(dh), options.min_contrast, 5 * sigma});
      hysteresis(d, float(t), float(std::max(options.weak_ratio * t, 3 * sigma)), out);
      return t;
    }
    case ThresholdMode::kSauvola: {
      blur121(l, w, h);
      // Integral images of L and L^2 give each window's mean and variance
      // in O(1).
      const int iw = w + 1;
      std::vector<double> sum(std::size_t(iw) * (h + 1), 0.0), sq(sum.size(), 0.0);
      for (int y = 0; y < h; ++y) {
        double row = 0, row_sq = 0;
        for (int x = 0; x < w; ++x) {
          const double v = l[std::size_t(y) * w + x];
          row += v;
          row_sq += v * v;
          sum[std::size_t(y + 1) * iw + x + 1] = sum[std::size_t(y) * iw + x + 1] + row;
          sq[std::size_t(y + 1) * iw + x + 1] = sq[std::size_t(y) * iw + x + 1] + row_sq;
        }
      }
      const int r = window / 2;
      constexpr double kR = 0.5;  // dynamic range of the standard deviation on [0, 1]
      for (int y = 0; y < h; ++y) {
        const int ya = std::max(0, y - r), yb = std::min(h, y + r + 1);
        for (int x = 0; x < w; ++x) {
          const int xa = std::max(0, x - r), xb = std::min(w, x + r + 1);
          const double n = double(yb - ya) * (xb - xa);
          auto box = [&](const std::vector<double>& s) {
            return s[std::size_t(yb) * iw + xb] - s[std::size_t(ya) * iw + xb] -
                   s[std::size_t(yb) * iw + xa] + s[std::size_t(ya) * iw + xa];
          };
          const double m = box(sum) / n;
          const double sd = std::sqrt(std::max(0.0, box(sq) / n - m * m));
          const double t = m * (1 + options.sauvola_k * (sd / kR - 1));
          const double v = l[std::size_t(y) * w + x];
          // Also at least min_contrast darker than the local mean, so flat
          // noise on blank paper stays paper.
          out.bits[out.index(x, y)] = v < t && v < m * (1 - options.min_contrast);
        }
      }
      return options.sauvola_k;
    }
    case ThresholdMode::kOtsu:
    case ThresholdMode::kFixed: {
      blur121(l, w, h);
      std::array<double, 256> lh{};
      for (float v : l) lh[bin256(v)] += 1;
      const double t =
          options.threshold == ThresholdMode::kOtsu ? otsuThreshold(lh) : options.fixed_threshold;
      requireContrast(l, t, options.min_contrast, source);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) out.bits[out.index(x, y)] = l[std::size_t(y) * w + x] < t;
      }
      return t;
    }
  }
  return 0;
}

int removeSpecks(PaddedBitmap& image, double min_size) {
  if (min_size <= 1) return 0;
  std::vector<std::uint8_t> seen(image.bits.size(), 0);
  std::vector<int> pixels;
  int removed = 0;
  for (int i = 0; i < int(image.bits.size()); ++i) {
    if (!image.bits[i] || seen[i]) continue;
    const Component c = floodComponent(image, i, 1, true, seen, pixels);
    if (smallerThan(c, min_size)) {
      for (int p : pixels) image.bits[p] = 0;
      ++removed;
    }
  }
  return removed;
}

void fillPinholes(PaddedBitmap& image, double min_size) {
  if (min_size <= 1) return;
  std::vector<std::uint8_t> seen(image.bits.size(), 0);
  std::vector<int> pixels;
  // The padding is one paper component touching the border: start there
  // so the big outer paper is labelled once.
  for (int i = 0; i < int(image.bits.size()); ++i) {
    if (image.bits[i] || seen[i]) continue;
    const Component c = floodComponent(image, i, 0, false, seen, pixels);
    if (!c.touches_border && smallerThan(c, min_size)) {
      for (int p : pixels) image.bits[p] = 1;
    }
  }
}

namespace {

// Neighbours in the order N, NE, E, SE, S, SW, W, NW as bits 0..7.
unsigned neighbourMask(const std::uint8_t* bits, int i, const std::array<int, 8>& offsets) {
  unsigned mask = 0;
  for (int k = 0; k < 8; ++k) mask |= unsigned(bits[i + offsets[k]] != 0) << k;
  return mask;
}

// Yokoi's 8-connectivity number: how many 8-connected pieces of ink touch
// the centre pixel through its ring. 1 means the pixel is "simple":
// removing it changes no connectivity (no piece splits, none vanishes, no
// hole opens or closes). 0 is an isolated or interior pixel.
int yokoi8(unsigned mask) {
  // Ring in Yokoi's order x1..x8 = E, NE, N, NW, W, SW, S, SE.
  static constexpr int kOrder[8] = {2, 1, 0, 7, 6, 5, 4, 3};
  auto off = [&](int k) { return int(!((mask >> kOrder[k & 7]) & 1)); };
  int n = 0;
  for (int k = 0; k < 8; k += 2) n += off(k) - off(k) * off(k + 1) * off(k + 2);
  return n;
}

}  // namespace

void thinToSkeleton(PaddedBitmap& image) {
  const auto offsets = image.neighbourOffsets();
  std::uint8_t* bits = image.bits.data();
  std::vector<int> ink;
  for (int i = 0; i < int(image.bits.size()); ++i) {
    if (bits[i]) ink.push_back(i);
  }
  // Directional thinning, in the manner of Zhang and Suen (1984): peel one
  // layer of border pixels from the north, south, east and west sides in
  // turn, until nothing changes, so the skeleton stays centred. A pixel is
  // peeled if it is simple (yokoi8 == 1) and not an end (two or more ink
  // neighbours). Zhang-Suen decides a whole layer in parallel, which erases
  // lines two pixels thick on the diagonal; here the candidates of a layer
  // are collected first and each is re-checked as it is removed, so every
  // removal keeps the topology and no line can vanish. The result has no
  // simple pixel left but ends: one pixel wide, 8-connected, no staircase.
  constexpr int kSides[4] = {0, 4, 2, 6};  // N, S, E, W in neighbourOffsets order
  std::vector<int> candidates;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int side : kSides) {
      const int outward = offsets[side];
      candidates.clear();
      for (int i : ink) {
        if (bits[i] && !bits[i + outward]) candidates.push_back(i);
      }
      for (int i : candidates) {
        const unsigned m = neighbourMask(bits, i, offsets);
        if (std::popcount(m) >= 2 && yokoi8(m) == 1) {
          bits[i] = 0;
          changed = true;
        }
      }
    }
    std::erase_if(ink, [&](int i) { return !bits[i]; });
  }
}

}  // namespace trace_detail
}  // namespace mannequin::sketch
