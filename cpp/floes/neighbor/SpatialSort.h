// Spatial sort of the grains (docs/model.md §8): storage order along a Morton (Z-order) curve, so
// that grains near in space are near in memory (the pair loops, the gather and the forcing's
// blocks then read neighbouring cache lines). Ids break ties: the order depends on the positions
// and ids only, never on the previous storage order.
#pragma once

#include "floes/state/Grains.h"

#include <vector>

namespace floes {

/// The storage positions of the grains in Morton order of their positions quantised to 16 bits
/// per axis over the grains' bounding box (Grains::permute takes it).
std::vector<Index> morton_order(const Grains& g);

}  // namespace floes
