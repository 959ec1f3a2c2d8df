#include "mannequin/core/png.h"

#include <cairo.h>

#include "mannequin/core/error.h"

namespace mannequin {

void writePngAndDestroy(cairo_surface_t* surface, const std::string& path) {
  const cairo_status_t status = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw InputError("cannot write " + path + " (" + cairo_status_to_string(status) +
                     "): check that the folder exists and is writable");
  }
}

}  // namespace mannequin
