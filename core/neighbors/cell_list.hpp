#pragma once
// Uniform cell grid over the cell's particles, built by counting sort: periodic
// in x; in y open (particles beyond the grid's y-range are clamped into the
// edge rows, which only costs extra distance checks there), or periodic over
// [0, L_y) for a Lees–Edwards box.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "box.hpp"

namespace rheo2d {

class CellList {
 public:
  // Cells are at least `min_cell` wide in both directions; at least three
  // columns are required so the periodic stencil never visits a column twice.
  void build(const double* x, const double* y, std::size_t n, const Box& box, double min_cell);

  int columns() const { return ncx_; }
  int rows() const { return ncy_; }
  int cell_of(std::size_t i) const { return cell_of_[i]; }
  int cell_index(int cx, int cy) const { return cy * ncx_ + cx; }
  double cell_width() const { return 1.0 / inv_wx_; }
  // Particles in cell c: sorted()[start(c) .. start(c+1)).
  std::uint32_t start(int c) const { return start_[c]; }
  const std::vector<std::uint32_t>& sorted() const { return sorted_; }

 private:
  int ncx_ = 0, ncy_ = 0;
  double inv_wx_ = 0, inv_wy_ = 0, y0_ = 0;
  std::vector<int> cell_of_;
  std::vector<std::uint32_t> start_, sorted_;
};

}  // namespace rheo2d
