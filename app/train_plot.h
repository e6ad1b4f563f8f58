// The loss-curve PNG of `tactile train`: the total loss and each energy term per logged step on
// a log scale, with axes, tick labels and a legend drawn in a built-in 5x7 pixel font (no
// font library), written atomically with stb_image_write.
#pragma once

#include "retarget/torch/train.h"

#include <string>
#include <vector>

namespace tactile::cli {

/// Writes the curve of `history` to `path` (PNG, 960 x 540). An empty history writes an empty
/// plot. Throws tactile::Error naming the file when it cannot be written.
void write_loss_plot(const std::string& path, const std::vector<TrainLogEntry>& history);

} // namespace tactile::cli
