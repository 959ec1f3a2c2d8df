// The heatmaps' cell centres in the raster's [-1, 1] coordinates (x right,
// y down). The soft-argmax (network.cpp) and the heatmap loss (training.cpp)
// must place the cells alike, or the loss would pull every joint by half a
// cell; grid_sample with align_corners false (sampleFeatures) agrees too.
// Internal to the interpret module.
#pragma once

#include <torch/torch.h>

namespace mannequin::interpret::detail {

// [cells]: the centre of cell i is (i + 0.5) / cells * 2 - 1.
inline torch::Tensor heatmapCellCentres(int64_t cells, const torch::TensorOptions& options) {
  return (torch::arange(cells, options) + 0.5) / cells * 2 - 1;
}

}  // namespace mannequin::interpret::detail
