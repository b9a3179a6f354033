#include "neighbors/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rheo2d {

void CellList::build(const double* x, const double* y, std::size_t n, const Box& box,
                     double min_cell) {
  ncx_ = static_cast<int>(std::floor(box.lx / min_cell));
  if (ncx_ < 3)
    throw std::invalid_argument("cell list: box width " + std::to_string(box.lx) +
                                " holds fewer than 3 cells of " + std::to_string(min_cell));
  inv_wx_ = ncx_ / box.lx;
  if (box.periodic_y()) {
    // Lees–Edwards: rows tile [0, L_y) exactly. Three rows at least, so a
    // cell's row above is never its row below; four columns, so the shifted
    // stencil across the boundary (four cells wide) never visits one twice.
    y0_ = 0.0;
    ncy_ = static_cast<int>(std::floor(box.ly / min_cell));
    if (ncy_ < 3 || ncx_ < 4)
      throw std::invalid_argument("cell list: a Lees-Edwards box of " + std::to_string(box.lx) + " x " +
                                  std::to_string(box.ly) + " holds fewer than 4 x 3 cells of " +
                                  std::to_string(min_cell));
    inv_wy_ = ncy_ / box.ly;
  } else {
    double ymin = y[0], ymax = y[0];
    for (std::size_t i = 1; i < n; ++i) {
      ymin = std::min(ymin, y[i]);
      ymax = std::max(ymax, y[i]);
    }
    y0_ = ymin;
    ncy_ = std::max(1, static_cast<int>(std::floor((ymax - ymin) / min_cell)));
    inv_wy_ = ncy_ / std::max(ymax - ymin, min_cell);
  }

  const int ncells = ncx_ * ncy_;
  cell_of_.resize(n);
  start_.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>(x[i] * inv_wx_), 0, ncx_ - 1);
    const int cy = std::clamp(static_cast<int>((y[i] - y0_) * inv_wy_), 0, ncy_ - 1);
    cell_of_[i] = cell_index(cx, cy);
    ++start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < ncells; ++c) start_[c + 1] += start_[c];
  sorted_.resize(n);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

}  // namespace rheo2d
