#include "neighbors/verlet_list.hpp"

#include <algorithm>
#include <cmath>

namespace rheo2d {

namespace {
bool wall_pair(const ParticleStore& p, std::size_t i, std::size_t j) {
  return i >= p.n_flowing && j >= p.n_flowing;
}
}  // namespace

void VerletList::build(const ParticleStore& p, const Box& box, double strain, double y_bottom) {
  const std::size_t n = p.size();
  r_max_ = *std::max_element(p.radius.begin(), p.radius.end());
  cells_.build(p.x.data(), p.y.data(), n, box, 2.0 * r_max_ + reach_ + skin_);

  // Half stencil: own cell (j after i in cell order) plus E, NW, N, NE.
  const int ncx = cells_.columns(), ncy = cells_.rows();
  const auto& sorted = cells_.sorted();
  std::vector<std::uint32_t> rank(n);  // position of each particle inside its cell's run
  for (std::uint32_t k = 0; k < n; ++k) rank[sorted[k]] = k;

  list_.offset.assign(n + 1, 0);
  list_.neighbor.clear();
  list_.neighbor.reserve(4 * n);
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* r = p.radius.data();
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cells_.cell_of(i), cx = c % ncx, cy = c / ncx;
    auto scan = [&](int ccx, int ccy, std::uint32_t from) {
      if (ccy < 0 || ccy >= ncy) return;
      const int cc = cells_.cell_index(((ccx % ncx) + ncx) % ncx, ccy);
      for (std::uint32_t k = std::max(from, cells_.start(cc)); k < cells_.start(cc + 1); ++k) {
        const std::uint32_t j = sorted[k];
        if (wall_pair(p, i, j)) continue;
        double dx = x[i] - x[j], dy = y[i] - y[j];
        box.minimum_image(dx, dy);
        const double cut = r[i] + r[j] + reach_ + skin_;
        if (dx * dx + dy * dy < cut * cut) list_.neighbor.push_back(j);
      }
    };
    scan(cx, cy, rank[i] + 1);
    scan(cx + 1, cy, 0);
    if (cy + 1 < ncy) {
      scan(cx - 1, cy + 1, 0);
      scan(cx, cy + 1, 0);
      scan(cx + 1, cy + 1, 0);
    } else if (box.periodic_y()) {
      // Lees–Edwards: the row above is row 0 of the image box, shifted by the
      // offset, so the cells within reach of this one are the four of row 0
      // covering x in [(cx - 1) w, (cx + 2) w) - offset.
      const int first = static_cast<int>(std::floor(cx - 1 - box.offset / cells_.cell_width()));
      for (int d = 0; d < 4; ++d) scan(first + d, 0, 0);
    }
    list_.offset[i + 1] = static_cast<std::uint32_t>(list_.neighbor.size());
  }

  x_ref_.assign(p.x.begin(), p.x.end());
  y_ref_.assign(p.y.begin(), p.y.end());
  strain_ref_ = strain;
  y_bottom_ = y_bottom;
}

bool VerletList::needs_rebuild(const ParticleStore& p, const Box& box, double strain,
                               double consumed) const {
  if (x_ref_.size() != p.size()) return true;
  const double dg = strain - strain_ref_;
  const double affine_budget = std::abs(dg) * (2.0 * r_max_ + reach_ + skin_) + consumed;
  if (affine_budget >= skin_) return true;
  const double limit = 0.5 * (skin_ - affine_budget);
  const double limit2 = limit * limit;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const std::size_t n = p.size();
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Subtract the affine shift before taking the nearest image: in a tall
    // cell the shift itself can exceed L_x/2 and would wrap.
    // A particle that crossed a Lees–Edwards boundary is compared as the
    // image it continues (the nearest image of its reference).
    double dx = x[i] - x_ref_[i] - dg * (y_ref_[i] - y_bottom_);
    double dy = y[i] - y_ref_[i];
    box.minimum_image(dx, dy);
    worst = std::max(worst, dx * dx + dy * dy);
  }
  return worst > limit2;
}

PairList brute_force_pairs(const ParticleStore& p, const Box& box, double skin) {
  PairList out;
  const std::size_t n = p.size();
  out.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (wall_pair(p, i, j)) continue;
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      box.minimum_image(dx, dy);
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dy * dy < cut * cut) out.neighbor.push_back(static_cast<std::uint32_t>(j));
    }
    out.offset[i + 1] = static_cast<std::uint32_t>(out.neighbor.size());
  }
  return out;
}

}  // namespace rheo2d
