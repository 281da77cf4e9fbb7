// Spatial sort of the grains (docs/contacts.md, "Neighbour search"): storage order row by row, so
// that grains near in space are near in memory and a grain's contact and bond partners lie
// within about two rows of it (the pair loops, the gather and the forcing's blocks then read
// cache lines read a moment before). Ids break ties: the order depends on the positions and ids
// only, never on the previous storage order.
#pragma once

#include "floes/state/Grains.h"

#include <vector>

namespace floes {

/// The width of a band of row_order(), in rows: a row of a band then holds few enough grains
/// (about this many where the grains are about a row apart) for two rows of the grains' arrays
/// to stay in a core's L2 cache.
constexpr double kRowsPerBand = 512.0;

/// The storage positions of the grains (Grains::permute takes it) in banded row order over
/// their bounding box: rows of height `row` [m] (the neighbour lists' cell size: a pair's grains
/// lie in one row or in adjacent ones) run along the box's shorter side, the across axis, and
/// follow each other along the longer one; the across axis is cut into bands kRowsPerBand rows
/// wide. Order: band, row, position along the row, id.
std::vector<Index> row_order(const Grains& g, double row);

}  // namespace floes
