#include "neighbors/verlet_list.hpp"

#include <algorithm>
#include <cmath>

#include "contact/ellipse_contact.hpp"

namespace rheo2d {

namespace {
bool wall_pair(const ParticleStore& p, std::size_t i, std::size_t j) {
  return i >= p.n_flowing && j >= p.n_flowing;
}

// Where the grown ellipse touches the Minkowski sum (grown_ellipse_axes):
// c0 = cos^2 of the angle from the major axis. The list's length hardly
// depends on c0 (in the ellipse benchmark cell, alpha = 3: 2.7-2.8 pairs per
// particle for c0 in [0, 1], shortest at 0.5), against 3.15 for the scaled
// ellipse below and 5.9 for bounding circles.
constexpr double kGrownTangentC0 = 0.5;
}  // namespace

// Grown shape. With c = cos^2 phi (phi the angle of the direction from the
// major axis), the support function of the coaxial ellipse of semi-axes
// (A, B) is sqrt(A^2 c + B^2 (1 - c)), and that of the Minkowski sum of the
// ellipse (a, b) with the disc of radius t is h(c) + t, h(c) = sqrt(b^2 +
// (a^2 - b^2) c). So A^2 = a^2 + p, B^2 = b^2 + q contains the sum iff
//   p c + q (1 - c) >= (h(c) + t)^2 - h(c)^2 = 2 t h(c) + t^2  on [0, 1]:
// a line above a concave function of c, which any tangent line of it is. The
// tangent at c0 gives p, q = its values at 1 and 0, and the grown ellipse
// touches the sum in the directions c = c0 (and is exact for discs: p = q =
// 2 t a + t^2, A = B = a + t). The ellipse scaled by sigma = 1 + t / b about
// its centre (support sigma h >= h + t since h >= b) also contains the sum:
// it is the line p = (sigma^2 - 1) a^2, q = (sigma^2 - 1) b^2 = 2 t b + t^2,
// through the c0 = 0 tangent's value at c = 0 but steeper by
// t (a^2 - b^2) (1 + t / b) / b, so looser (its list is 15 % longer).
GrownAxes grown_ellipse_axes(double a, double b, double t) {
  const double c0 = kGrownTangentC0;
  const double d = a * a - b * b;
  const double h0 = std::sqrt(b * b + d * c0);
  const double value = 2.0 * t * h0 + t * t, slope = t * d / h0;
  const double p = value + slope * (1.0 - c0), q = value - slope * c0;
  return {std::sqrt(a * a + p), std::sqrt(b * b + q)};
}

void VerletList::build(const ParticleStore& p, const Box& box, double shear_strain, double y_bottom) {
  const std::size_t n = p.size();
  r_max_ = *std::max_element(p.radius.begin(), p.radius.end());
  cells_.build(p.x.data(), p.y.data(), n, box, 2.0 * r_max_ + reach_ + skin_);
  oriented_ = p.ellipses && reach_ == 0.0;
  // A listed pair was within the cutoff 2 r_max + reach + skin at the build;
  // until the rebuild test fires, the relative affine shift |dg| |r_ij| and
  // the two non-affine displacements (each below skin / 2) add less than a
  // skin each, so 2 r_max + reach + 3 skin bounds it. One skin more of margin.
  list_.span = 2.0 * r_max_ + reach_ + 4.0 * skin_;
  if (oriented_)
    build_pairs<true>(p, box);
  else
    build_pairs<false>(p, box);

  x_ref_.assign(p.x.begin(), p.x.end());
  y_ref_.assign(p.y.begin(), p.y.end());
  if (oriented_)
    theta_ref_.assign(p.theta.begin(), p.theta.end());
  else
    aligned_vector<double>().swap(theta_ref_);
  strain_ref_ = shear_strain;
  y_bottom_ = y_bottom;
}

template <bool Oriented>
void VerletList::build_pairs(const ParticleStore& p, const Box& box) {
  const std::size_t n = p.size();

  // Half stencil: own cell (j after i in cell order) plus E, NW, N, NE.
  const int ncx = cells_.columns(), ncy = cells_.rows();
  const auto& sorted = cells_.sorted();
  std::vector<std::uint32_t> rank(n);  // position of each particle inside its cell's run
  for (std::uint32_t k = 0; k < n; ++k) rank[sorted[k]] = k;

  list_.offset.assign(n + 1, 0);
  // Room for the last build's count and 1/16 more (a build differs from the
  // last by a few pairs in a hundred); the first build grows as it goes.
  // Trimmed after the build when far too large (the first few), so the list
  // holds ~4.3 bytes per pair rather than up to twice that.
  const std::size_t last = list_.neighbor.size();
  list_.neighbor.clear();
  list_.neighbor.reserve(last + last / 16);
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* r = p.radius.data();
  // Oriented: the grown shapes, and the radii of their inscribed circles
  // (B_i + B_j > |r| proves an overlap without the contact function).
  aligned_vector<EllipseShape> grown;
  aligned_vector<double> inner;
  if constexpr (Oriented) {
    grown.resize(n);
    inner.resize(n);
    ellipse_shapes(n, r, p.minor.data(), p.theta.data(), grown.data());
    const double t = 0.5 * skin_;
    for (std::size_t i = 0; i < n; ++i) {
      const GrownAxes g = grown_ellipse_axes(r[i], p.minor[i], t);
      EllipseShape& e = grown[i];
      e.a2 = g.a * g.a;
      e.b2 = g.b * g.b;
      e.d = e.a2 - e.b2;
      e.det = e.a2 * e.b2;
      inner[i] = g.b;
    }
  }
  // The grown ellipses of i and j overlap (r = x_j - x_i: -dx, -dy): the
  // contact function's solve stops at the first lambda with F(lambda) >= 1,
  // a proof of s >= 1; anything else (s < 1, or s = 1 to round-off) lists.
  [[maybe_unused]] auto grown_overlap = [&](std::size_t i, std::size_t j, double dx, double dy, double r2) {
    const double bsum = inner[i] + inner[j];
    if (r2 < bsum * bsum) return true;  // (coincident centres included)
    return !pw_maximum(grown[i], grown[j], -dx, -dy, r2, kEllipseLambdaAuto, kEllipseNewtonTol).apart;
  };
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
        const double r2 = dx * dx + dy * dy;
        if constexpr (Oriented) {
          if (r2 < cut * cut && grown_overlap(i, j, dx, dy, r2)) list_.neighbor.push_back(j);
        } else {
          if (r2 < cut * cut) list_.neighbor.push_back(j);
        }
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
  if (list_.neighbor.capacity() > list_.neighbor.size() + list_.neighbor.size() / 8) list_.neighbor.shrink_to_fit();
  list_.index_owners();
}

bool VerletList::needs_rebuild(const ParticleStore& p, const Box& box, double shear_strain,
                               double consumed) const {
  if (x_ref_.size() != p.size()) return true;
  const double dg = shear_strain - strain_ref_;
  const double affine_budget = std::abs(dg) * (2.0 * r_max_ + reach_ + skin_) + consumed;
  if (affine_budget >= skin_) return true;
  const double limit = 0.5 * (skin_ - affine_budget);
  const double limit2 = limit * limit;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const std::size_t n = p.size();
  if (oriented_) {
    // The per-particle bound D_i = |d_i| + (a_i - b_i) min(|dtheta_i|, 1) (header).
    const double* th = p.theta.data();
    const double* a = p.radius.data();
    const double* b = p.minor.data();
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double dx = x[i] - x_ref_[i] - dg * (y_ref_[i] - y_bottom_);
      double dy = y[i] - y_ref_[i];
      box.minimum_image(dx, dy);
      const double turn = std::min(std::abs(th[i] - theta_ref_[i]), 1.0);
      worst = std::max(worst, std::sqrt(dx * dx + dy * dy) + (a[i] - b[i]) * turn);
    }
    return worst > limit;
  }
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
  out.index_owners();
  return out;
}

}  // namespace rheo2d
