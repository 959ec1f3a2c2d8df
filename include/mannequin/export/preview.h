// PNG pictures of posed mannequins, for people to look at: a shaded
// wooden mannequin on a floor grid, orthographic, from one or more views;
// and contact sheets of many poses. Drawn with Cairo (painter's algorithm
// over the mesh triangles, Lambert shading).
#pragma once

#include <string>
#include <vector>

#include "mannequin/body/body.h"

namespace mannequin::exporter {

struct PreviewView {
  double azimuth_deg = 0.0;     // camera around +Y; 0 = in front of the figure (on +Z), 90 = on its left
  double elevation_deg = 10.0;  // camera above the horizon, degrees
};

struct PreviewOptions {
  int cell_width = 320, cell_height = 400;  // pixels per view
  std::vector<PreviewView> views = {{0, 10}, {45, 10}, {90, 10}};
  bool floor = true;
  std::string caption;  // drawn at the top left when not empty
};

// Writes a PNG with one cell per view side by side. Throws InputError if the file cannot be written.
void writePosePreview(const std::string& path, const body::Pose& pose, const body::BodyShape& shape,
                      const PreviewOptions& options = {});

struct SheetItem {
  std::string caption;
  body::Pose pose;
};
// A grid of poses (columns wide), each from one view with its caption.
void writeContactSheet(const std::string& path, const std::vector<SheetItem>& items,
                       const body::BodyShape& shape, int columns = 8, PreviewView view = {30, 10},
                       int cell_width = 200, int cell_height = 250);

}  // namespace mannequin::exporter
