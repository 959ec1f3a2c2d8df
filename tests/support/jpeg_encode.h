// Encodes 8-bit RGB pixels as a JPEG in memory, optionally with an APP1
// (EXIF) block: how the tests and benchmarks make camera-like photos of a
// drawing for the tracer. Callers link JPEG::JPEG.
#pragma once

#include <cstddef>
#include <cstdio>  // before jpeglib.h
#include <cstdlib>
#include <vector>

#include <jpeglib.h>

namespace mannequin::test_support {

// rgb: [height][width][3], rows top to bottom. quality in [1, 100].
inline std::vector<std::byte> encodeRgbJpeg(const std::vector<unsigned char>& rgb, int width, int height, int quality,
                                            const std::vector<unsigned char>& app1 = {}) {
  jpeg_compress_struct cinfo{};
  jpeg_error_mgr errors{};
  cinfo.err = jpeg_std_error(&errors);
  jpeg_create_compress(&cinfo);
  unsigned char* out = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&cinfo, &out, &size);
  cinfo.image_width = JDIMENSION(width);
  cinfo.image_height = JDIMENSION(height);
  cinfo.input_components = 3;
  cinfo.in_color_space = JCS_RGB;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  if (!app1.empty()) jpeg_write_marker(&cinfo, JPEG_APP0 + 1, app1.data(), unsigned(app1.size()));
  while (cinfo.next_scanline < cinfo.image_height) {
    const unsigned char* row = rgb.data() + std::size_t(cinfo.next_scanline) * width * 3;
    JSAMPROW rows[] = {const_cast<unsigned char*>(row)};
    jpeg_write_scanlines(&cinfo, rows, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  std::vector<std::byte> jpeg(reinterpret_cast<const std::byte*>(out), reinterpret_cast<const std::byte*>(out) + size);
  std::free(out);
  return jpeg;
}

}  // namespace mannequin::test_support
