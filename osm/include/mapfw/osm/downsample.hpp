#pragma once
// Block-wise downsampling that keeps the map in one piece, for the paper's
// European suite (256 x 256 OSM tiles shown to the solvers as 60 x 60 maps).
#include "mapfw/core/grid.hpp"

namespace mapfw::osm {

// Each output cell stands for a block of source cells (blocks differ by at most
// one cell in size when the sizes do not divide). Only the source's largest
// 4-connected component counts: a block is free when that component fills at
// least `min_free_share` of it. Blocks that the component touches but fills
// less are then opened, nearest first, just enough to join every free piece
// into one, so the result is a single component that follows the original's
// streets. Isolated pockets of the source are dropped.
Grid downsample_connected(const Grid& source, int rows, int cols, double min_free_share = 0.5);

}  // namespace mapfw::osm
