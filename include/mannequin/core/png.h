// PNG files from Cairo image surfaces, for every module that draws a
// picture for people (pose previews, contact sheets, rasters, training
// curves, evaluation sheets), so a file that cannot be written says the
// same thing everywhere.
#pragma once

#include <string>

typedef struct _cairo_surface cairo_surface_t;  // as cairo.h declares it

namespace mannequin {

// Writes `surface` to `path` as a PNG and destroys it, written or not.
// Throws InputError naming the path and what to check if it cannot.
void writePngAndDestroy(cairo_surface_t* surface, const std::string& path);

}  // namespace mannequin
