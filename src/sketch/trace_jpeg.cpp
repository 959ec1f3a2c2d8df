// JPEG decoding for the tracer: a phone photo of a pen sketch. libjpeg-turbo
// decodes (shrinking by 1/2, 1/4 or 1/8 in the DCT when the photo is at
// least twice the working size), libexif reads the camera's orientation tag
// so a photo taken with the phone held upright reads upright, and the
// shared downscaling of workingImage() does the rest.
#include <cstdio>  // before jpeglib.h, which uses FILE and size_t

#include <jpeglib.h>

#include <jerror.h>  // after jpeglib.h: the warning codes
#include <libexif/exif-data.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "mannequin/core/error.h"
#include "mannequin/sketch/trace.h"

namespace mannequin::sketch {

namespace {

// libjpeg reports a fatal error by calling error_exit, which must not
// return; it jumps back to the setjmp of the libjpeg call in progress. Only
// trivially destructible locals live in the frames it jumps over.
struct JpegErrors {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
  bool cut_short;  // libjpeg's "premature end of data" warning
};

void jumpOnError(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, errors->message);
  std::longjmp(errors->jump, 1);
}

// Warnings are not printed: a damaged file becomes an InputError, the
// benign ones (extraneous bytes) are ignored.
void noteWarning(j_common_ptr cinfo, int level) {
  auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
  if (level < 0 && cinfo->err->msg_code == JWRN_JPEG_EOF) errors->cut_short = true;
}

struct Decompressor {
  jpeg_decompress_struct cinfo{};
  JpegErrors errors{};
  Decompressor() {
    cinfo.err = jpeg_std_error(&errors.manager);
    errors.manager.error_exit = jumpOnError;
    errors.manager.emit_message = noteWarning;
    jpeg_create_decompress(&cinfo);
  }
  ~Decompressor() { jpeg_destroy_decompress(&cinfo); }
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
};

// Reads the header and keeps the APP1 (EXIF) markers. False on a libjpeg
// error, with the message in d.errors.
bool readHeader(Decompressor& d, const std::byte* data, std::size_t size) {
  if (setjmp(d.errors.jump)) return false;
  jpeg_mem_src(&d.cinfo, reinterpret_cast<const unsigned char*>(data),
               static_cast<unsigned long>(size));
  jpeg_save_markers(&d.cinfo, JPEG_APP0 + 1, 0xFFFF);
  jpeg_read_header(&d.cinfo, TRUE);
  return true;
}

// Decodes into `rgb` (output_height rows of output_width x 3 bytes), which
// the caller sized after jpeg_calc_output_dimensions.
bool decodeRows(Decompressor& d, unsigned char* rgb) {
  if (setjmp(d.errors.jump)) return false;
  jpeg_start_decompress(&d.cinfo);
  const std::size_t row_bytes = std::size_t(d.cinfo.output_width) * 3;
  while (d.cinfo.output_scanline < d.cinfo.output_height) {
    unsigned char* row = rgb + std::size_t(d.cinfo.output_scanline) * row_bytes;
    jpeg_read_scanlines(&d.cinfo, &row, 1);
  }
  jpeg_finish_decompress(&d.cinfo);
  return true;
}

bool calcDimensions(Decompressor& d) {
  if (setjmp(d.errors.jump)) return false;
  jpeg_calc_output_dimensions(&d.cinfo);
  return true;
}

// The EXIF orientation (1 .. 8, 1 upright) of the first APP1 marker that
// holds EXIF data; 1 when there is none or it can't be read.
int exifOrientation(const jpeg_decompress_struct& cinfo) {
  for (jpeg_saved_marker_ptr m = cinfo.marker_list; m != nullptr; m = m->next) {
    if (m->marker != JPEG_APP0 + 1 || m->data_length < 6 ||
        std::memcmp(m->data, "Exif\0\0", 6) != 0)
      continue;
    std::unique_ptr<ExifData, decltype(&exif_data_unref)> exif(
        exif_data_new_from_data(m->data, m->data_length), &exif_data_unref);
    if (!exif) return 1;
    ExifEntry* entry = exif_content_get_entry(exif->ifd[EXIF_IFD_0], EXIF_TAG_ORIENTATION);
    if (entry == nullptr || entry->format != EXIF_FORMAT_SHORT || entry->components < 1) return 1;
    const int orientation = exif_get_short(entry->data, exif_data_get_byte_order(exif.get()));
    return orientation >= 1 && orientation <= 8 ? orientation : 1;
  }
  return 1;
}

}  // namespace

bool looksLikeJpeg(std::span<const std::byte> data) {
  return data.size() >= 3 && data[0] == std::byte{0xFF} && data[1] == std::byte{0xD8} &&
         data[2] == std::byte{0xFF};
}

RasterImage orientUpright(const RasterImage& stored, int orientation) {
  if (orientation < 1 || orientation > 8) throw InputError("EXIF orientation must be 1 to 8");
  const int w = stored.width, h = stored.height;
  const bool swaps = orientation >= 5;
  RasterImage out;
  out.width = swaps ? h : w;
  out.height = swaps ? w : h;
  out.pixels.resize(stored.pixels.size());
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) {
      // The stored pixel (x, y) shown at (u, v) when the image is upright.
      int x = u, y = v;
      switch (orientation) {
        case 2:  // mirrored left-right
          x = w - 1 - u;
          break;
        case 3:  // upside down
          x = w - 1 - u;
          y = h - 1 - v;
          break;
        case 4:  // mirrored top-bottom
          y = h - 1 - v;
          break;
        case 5:  // transposed
          x = v;
          y = u;
          break;
        case 6:  // to be turned 90 degrees clockwise
          x = v;
          y = h - 1 - u;
          break;
        case 7:  // transversed
          x = w - 1 - v;
          y = h - 1 - u;
          break;
        case 8:  // to be turned 90 degrees anticlockwise
          x = w - 1 - v;
          y = u;
          break;
        default:
          break;
      }
      out.pixels[std::size_t(v) * out.width + u] = stored.pixels[std::size_t(y) * w + x];
    }
  }
  return out;
}

WorkingImage decodeJpegInk(std::span<const std::byte> jpeg, const TraceOptions& options,
                           std::string_view source) {
  const std::string name(source);
  std::string why;
  if (!options.IsValid(&why)) throw InputError(name + ": trace options: " + why);
  if (!looksLikeJpeg(jpeg)) throw InputError(name + ": not a JPEG file");

  Decompressor d;
  auto fail = [&](const char* what) {
    return InputError(name + ": cannot decode the JPEG: " + what + " (" + d.errors.message + ")");
  };
  if (!readHeader(d, jpeg.data(), jpeg.size())) throw fail("no readable header");
  // Read before decoding: finishing the decode frees the saved markers.
  const int orientation = exifOrientation(d.cinfo);
  const JDIMENSION w = d.cinfo.image_width, h = d.cinfo.image_height;
  // Checked before the pixels are allocated: a few bytes can claim a
  // gigapixel image.
  if (double(w) * h > options.max_input_pixels) {
    throw InputError(name + ": the JPEG is " + std::to_string(w) + " x " + std::to_string(h) +
                     " pixels, more than the limit (" +
                     std::to_string(std::lround(options.max_input_pixels / 1e6)) + " megapixels)");
  }
  // CMYK (print workflows) has no conversion to RGB in libjpeg.
  if (d.cinfo.jpeg_color_space == JCS_CMYK || d.cinfo.jpeg_color_space == JCS_YCCK) {
    throw InputError(name + ": a CMYK JPEG: save it as an RGB or greyscale JPEG, or as PNG");
  }
  d.cinfo.out_color_space = JCS_RGB;
  // Shrink in the DCT (by 1/2, 1/4 or 1/8: cheap, and it averages) while
  // the image stays at least the working size; the area-averaging
  // downscale makes the last step. A 12-megapixel photo decodes at 1/2.
  const unsigned longest = std::max(w, h);
  unsigned denominator = 1;
  while (denominator < 8 && longest / (denominator * 2) >= unsigned(options.max_working_size)) {
    denominator *= 2;
  }
  d.cinfo.scale_num = 1;
  d.cinfo.scale_denom = denominator;
  if (!calcDimensions(d)) throw fail("bad image parameters");

  const int dw = int(d.cinfo.output_width), dh = int(d.cinfo.output_height);
  std::vector<unsigned char> rgb(std::size_t(dw) * dh * 3);
  if (!decodeRows(d, rgb.data())) throw fail("the file is damaged");
  if (d.errors.cut_short) {
    throw InputError(name + ": cannot decode the JPEG: the file is cut short");
  }

  RasterImage stored;
  stored.width = dw;
  stored.height = dh;
  stored.pixels.resize(std::size_t(dw) * dh);
  for (std::size_t i = 0; i < stored.pixels.size(); ++i) {
    // Rec. 709 luma of the sRGB-encoded values, as the PNG path reads them.
    const float luma =
        (0.2126f * rgb[3 * i] + 0.7152f * rgb[3 * i + 1] + 0.0722f * rgb[3 * i + 2]) / 255.0f;
    stored.pixels[i] = 1.0f - luma;
  }
  const bool swaps = orientation >= 5;
  WorkingImage out;
  try {
    // Upright as stored (the usual case): no copy of the pixels.
    out = orientation == 1 ? workingImage(stored, options)
                           : workingImage(orientUpright(stored, orientation), options);
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
  // Coordinates map back to the photo's own pixels, upright.
  out.source_width = int(swaps ? h : w);
  out.source_height = int(swaps ? w : h);
  return out;
}

}  // namespace mannequin::sketch
