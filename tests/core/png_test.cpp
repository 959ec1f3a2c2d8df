// The PNG writer every picture goes through: a file a PNG reader opens, and
// a clear error (not a crash or a silent miss) where it cannot write.
#include "mannequin/core/png.h"

#include <cairo.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "mannequin/core/error.h"

namespace mannequin {
namespace {

namespace fs = std::filesystem;

cairo_surface_t* redSquare() {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 8, 8);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 0, 0);
  cairo_paint(cr);
  cairo_destroy(cr);
  return surface;
}

TEST(WritePng, WritesAPictureThatReadsBack) {
  const fs::path path = fs::temp_directory_path() / ("mannequin_png_test_" + std::to_string(::getpid()) + ".png");
  writePngAndDestroy(redSquare(), path.string());
  cairo_surface_t* read = cairo_image_surface_create_from_png(path.string().c_str());
  ASSERT_EQ(cairo_surface_status(read), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(read), 8);
  cairo_surface_flush(read);
  const auto* pixel = reinterpret_cast<const std::uint32_t*>(cairo_image_surface_get_data(read));
  EXPECT_EQ(pixel[0] & 0xffffff, 0xff0000u);
  cairo_surface_destroy(read);
  fs::remove(path);
}

TEST(WritePng, AFolderThatIsNotThereIsAnErrorNamingThePath) {
  const std::string path = (fs::temp_directory_path() / "no-such-folder-for-mannequin" / "x.png").string();
  try {
    writePngAndDestroy(redSquare(), path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("folder exists"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mannequin
