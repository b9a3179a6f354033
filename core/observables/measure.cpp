#include "observables/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "observables/orientation.hpp"

#include "observables/strip_geometry.hpp"

namespace rheo2d {

namespace {

// Every field of a StripSums, in one order (StripSums or const StripSums).
template <class Sums>
auto all_fields(Sums& s) -> std::vector<decltype(s.area.data())> {
  return {s.area.data(), s.area_big.data(), s.mass.data(), s.m_vx.data(), s.m_vy.data(),
          s.m_omega.data(), s.kin_xx.data(), s.kin_xy.data(), s.kin_yy.data(), s.vir_xx.data(),
          s.vir_yy.data(), s.vir_xy.data(), s.vir_yx.data(), s.centres.data(),
          s.contacts_of_centres.data(), s.nonrattlers.data(), s.contacts_of_nonrattlers.data(),
          s.number_share.data(), s.diameter_share.data(), s.strip_area.data()};
}

void resize_all(StripSums& s, std::size_t n) {
  for (auto* v : {&s.area, &s.area_big, &s.mass, &s.m_vx, &s.m_vy, &s.m_omega, &s.kin_xx,
                  &s.kin_xy, &s.kin_yy, &s.vir_xx, &s.vir_yy, &s.vir_xy, &s.vir_yx, &s.centres,
                  &s.contacts_of_centres, &s.nonrattlers, &s.contacts_of_nonrattlers,
                  &s.number_share, &s.diameter_share, &s.strip_area})
    v->assign(n, 0.0);
}

// Index of the strip holding height y (the last k with edges[k] <= y), or
// -1. Found from where y would fall if the strips were equal, then stepped
// to the exact strip: the profile's strips are equal, and a binary search's
// unpredictable branches cost more than the rest of a sample's pass.
class StripIndex {
 public:
  explicit StripIndex(const std::vector<double>& edges)
      : e_(edges.data()), front_(edges.front()), back_(edges.back()), last_(static_cast<int>(edges.size()) - 2),
        per_length_((last_ + 1) / (back_ - front_)) {}
  int operator()(double y) const {
    if (!(y >= front_ && y < back_)) return -1;
    int k = std::min(static_cast<int>((y - front_) * per_length_), last_);
    while (e_[k] > y) --k;  // (e_[0] <= y)
    while (k < last_ && e_[k + 1] <= y) ++k;
    return k;
  }

 private:
  const double* e_;
  double front_, back_;
  int last_;
  double per_length_;
};
}  // namespace

std::size_t MeanFlow::bin(double y) const {
  const double k = std::floor((y - y0) * inv_width);
  return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(ux.size() - 1)));
}

MeanFlow mean_flow(const Snapshot& s, double bin_width) {
  const auto& p = s.particles;
  const double gap = s.walls.gap();
  const int bins = std::max(1, static_cast<int>(std::lround(gap / bin_width)));
  MeanFlow f;
  f.y0 = s.walls.y_bottom;
  f.inv_width = bins / gap;
  f.ux.assign(bins, 0.0);
  f.uy.assign(bins, 0.0);
  std::vector<double> m(bins, 0.0);
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    const std::size_t k = f.bin(p.y[i]);
    m[k] += p.mass[i];
    f.ux[k] += p.mass[i] * p.vx[i];
    f.uy[k] += p.mass[i] * p.vy[i];
  }
  for (int k = 0; k < bins; ++k) {
    if (m[k] > 0) {
      f.ux[k] /= m[k];
      f.uy[k] /= m[k];
    }
  }
  return f;
}

StripSums strip_sums(const Snapshot& s, const std::vector<double>& edges, const MeanFlow& flow) {
  const auto& p = s.particles;
  const std::size_t ns = edges.size() - 1, n = p.n_flowing;
  StripSums out;
  resize_all(out, ns);
  for (std::size_t k = 0; k < ns; ++k) out.strip_area[k] = s.box.lx * (edges[k + 1] - edges[k]);

  std::vector<int> contacts(n, 0);
  for (const auto& c : s.contacts) {
    if (c.i < n) ++contacts[c.i];
    if (c.j < n) ++contacts[c.j];
  }

  // Strips a particle overlaps, with the weight (area fraction) it has in
  // each. An ellipse's horizontal chords are those of the disc of radius Y
  // (its vertical semi-extent, sqrt(a^2 sin^2 theta + b^2 cos^2 theta))
  // scaled by ab / Y^2 (an affine image of that disc along x), so its area in
  // a strip is exact too. In a Lees–Edwards box a particle across the
  // boundary puts the rest of its area in through its image (row `image`,
  // moving at image * image_velocity relative to it).
  const double front = edges.front(), back = edges.back();
  const StripIndex strip_of(edges);
  const int images = s.box.periodic_y() ? 1 : 0;
  auto image_shift = [&](int image) { return image ? image * s.box.ly : 0.0; };  // (L_y is infinite between walls)
  auto for_each_strip = [&](std::size_t i, auto&& fn) {
    double r = p.radius[i], scale = 1.0;
    if (p.ellipses && i < n) {
      const double a = p.radius[i], b = p.minor[i], st = std::sin(p.theta[i]), ct = std::cos(p.theta[i]);
      r = std::sqrt(a * a * st * st + b * b * ct * ct);
      scale = a * b / (r * r);
    }
    const double total = std::numbers::pi * r * r;
    for (int image = -images; image <= images; ++image) {
      const double yc = p.y[i] + image_shift(image);
      if (image != 0 && (yc + r <= front || yc - r >= back)) continue;
      const int first = std::max(0, strip_of(std::max(yc - r, front)));
      // the area in strip k is below(edge k+1) - below(edge k); each edge once
      double below = disc_area_below(r, yc, edges[first]);
      for (std::size_t k = first; k < ns && edges[k] < yc + r; ++k) {
        const double below_next = disc_area_below(r, yc, edges[k + 1]);
        const double a = below_next - below;
        below = below_next;
        if (a > 0.0) fn(k, scale * a, a / total, image);
      }
    }
  };

  // Fluctuations about the local mean flow at the particle's centre, in the
  // same pass (the strip weights are computed once per particle). Without
  // inertia (overdamped dynamics) velocity fluctuations carry no momentum
  // flux: no kinetic stress, no temperature.
  for (std::size_t i = 0; i < n; ++i) {
    double dvx = 0, dvy = 0;
    if (s.inertial) {
      const std::size_t b = flow.bin(p.y[i]);
      dvx = p.vx[i] - flow.ux[b];
      dvy = p.vy[i] - flow.uy[b];
    }
    // the diameter in <d>: a disc's 2r, an ellipse's equal-area 2 sqrt(ab)
    const double diameter = p.ellipses ? 2.0 * std::sqrt(p.radius[i] * p.minor[i]) : 2.0 * p.radius[i];
    for_each_strip(i, [&](std::size_t k, double a, double w, int image) {
      out.area[k] += a;
      if (p.species[i]) out.area_big[k] += a;
      const double wm = w * p.mass[i];
      out.mass[k] += wm;
      out.m_vx[k] += wm * (image ? p.vx[i] + image * s.box.image_velocity : p.vx[i]);
      out.m_vy[k] += wm * p.vy[i];
      out.m_omega[k] += wm * p.omega[i];
      // d(y): each particle counts with the fraction of its area in the strip
      out.number_share[k] += w;
      out.diameter_share[k] += w * diameter;
      if (s.inertial) {
        out.kin_xx[k] += wm * dvx * dvx;
        out.kin_xy[k] += wm * dvx * dvy;
        out.kin_yy[k] += wm * dvy * dvy;
      }
    });
    const int k = strip_of(p.y[i]);
    if (k >= 0) {
      out.centres[k] += 1;
      out.contacts_of_centres[k] += contacts[i];
      if (contacts[i] >= 2) {
        out.nonrattlers[k] += 1;
        out.contacts_of_nonrattlers[k] += contacts[i];
      }
    }
  }
  // The branch segment's part in each strip (and, across a Lees–Edwards
  // boundary, its image's part).
  auto add_virial = [&](const ContactRecord& c) {
    for (int image = -images; image <= images; ++image) {
      const double yi = p.y[c.i] + image_shift(image), yj = yi - c.ry;
      const double lo = std::min(yi, yj), hi = std::max(yi, yj);
      if (image != 0 && (hi <= front || lo >= back)) continue;
      const int first = std::max(0, strip_of(std::max(lo, front)));
      for (std::size_t k = first; k < ns && edges[k] <= hi; ++k) {
        const double f = segment_fraction_in_strip(yi, yj, edges[k], edges[k + 1]);
        if (f == 0.0) continue;
        out.vir_xx[k] += f * c.rx * c.fx;
        out.vir_yy[k] += f * c.ry * c.fy;
        out.vir_xy[k] += f * c.rx * c.fy;
        out.vir_yx[k] += f * c.ry * c.fx;
      }
    }
  };
  for (const auto& c : s.contacts) add_virial(c);
  if (s.hydrodynamic)
    for (const auto& c : *s.hydrodynamic) add_virial(c);
  return out;
}

Sample measure_sample(const Snapshot& s, double wall_margin, double bin_width) {
  const auto& p = s.particles;
  const auto& w = s.walls;
  Sample out;
  out.gap = w.gap();
  out.wall_pressure = w.fy_top / (s.box.lx * w.pressure);
  out.wall_shear = -w.fx_top / (s.box.lx * w.pressure);
  out.wall_mu = out.wall_shear / out.wall_pressure;
  if (s.box.periodic_y())  // Lees–Edwards: no walls
    out.wall_pressure = out.wall_shear = out.wall_mu = std::numeric_limits<double>::quiet_NaN();

  const BulkRegion bulk = w.bulk(wall_margin);
  const std::vector<double> edges = {bulk.lo, bulk.hi};
  const StripSums b = strip_sums(s, edges, mean_flow(s, bin_width));
  const double area = b.strip_area[0], P = w.pressure;
  out.sxx = (b.vir_xx[0] + b.kin_xx[0]) / (area * P);
  out.syy = (b.vir_yy[0] + b.kin_yy[0]) / (area * P);
  out.shear = -(b.vir_yx[0] + b.kin_xy[0]) / (area * P);
  out.pressure = 0.5 * (out.sxx + out.syy);
  out.mu = out.shear / out.pressure;
  out.kinetic_pressure = 0.5 * (b.kin_xx[0] + b.kin_yy[0]) / (area * P);
  out.theta_yy = b.kin_yy[0] / (area * P) / out.pressure;
  out.phi = b.area[0] / area;
  out.z = b.centres[0] > 0 ? b.contacts_of_centres[0] / b.centres[0] : 0.0;
  out.z_nonrattler = b.nonrattlers[0] > 0 ? b.contacts_of_nonrattlers[0] / b.nonrattlers[0] : 0.0;
  out.rattler_fraction = b.centres[0] > 0 ? 1.0 - b.nonrattlers[0] / b.centres[0] : 0.0;
  // <d> = 1 and rho = 1: I = |gamma_dot| / sqrt(pressure).
  out.inertial_number = out.pressure > 0 ? std::abs(s.shear_rate) / std::sqrt(out.pressure * P) : 0.0;

  double ke = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    const double inertia = p.inv_inertia[i] > 0 ? 1.0 / p.inv_inertia[i] : 0.0;
    ke += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) +
          0.5 * inertia * p.omega[i] * p.omega[i];
  }
  out.kinetic_energy = p.n_flowing ? ke / (p.n_flowing * P) : 0.0;
  if (p.ellipses && p.n_flowing > 0) {
    const OrientationalOrder o = orientational_order(std::span<const double>(p.theta.data(), p.n_flowing));
    out.s2 = o.s2;
    out.director_angle = o.director_to_y_deg;
    out.mean_abs_angle = o.mean_abs_angle_to_y_deg;
    orientation_pdf(std::span<const double>(p.theta.data(), p.n_flowing), out.orientation_pdf);
  } else {
    out.s2 = out.director_angle = out.mean_abs_angle = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

void ProfileAccumulator::add(const Snapshot& s) {
  const double gap = s.walls.gap();
  if (n_ == 0) resize_all(sum_, bins_);
  std::vector<double> edges(bins_ + 1);
  for (int k = 0; k <= bins_; ++k) edges[k] = s.walls.y_bottom + gap * k / bins_;
  StripSums now = strip_sums(s, edges, mean_flow(s, gap / bins_));
  // Every field is summed as a density (per unit strip area) so that samples
  // weigh equally while the gap breathes; ratios (mean velocity, Z) are formed
  // from these sums at the end.
  auto src = all_fields(now);
  auto dst = all_fields(sum_);
  for (std::size_t f = 0; f < src.size(); ++f)
    for (int k = 0; k < bins_; ++k) dst[f][k] += src[f][k] / now.strip_area[k];
  if (s.particles.ellipses && s.particles.n_flowing > 0) {
    OrientationPdf pdf;
    orientation_pdf(std::span<const double>(s.particles.theta.data(), s.particles.n_flowing), pdf);
    for (int k = 0; k < kOrientationBins; ++k) pdf_sum_[k] += pdf[k];
    ++pdf_n_;
  }
  ++n_;
  gap_sum_ += gap;
  pressure_ = s.walls.pressure;
}

void ProfileAccumulator::merge(const ProfileAccumulator& other) {
  if (other.n_ == 0) return;
  if (n_ == 0) {
    *this = other;
    return;
  }
  auto src = all_fields(other.sum_);
  auto dst = all_fields(sum_);
  for (std::size_t f = 0; f < src.size(); ++f)
    for (int k = 0; k < bins_; ++k) dst[f][k] += src[f][k];
  for (int k = 0; k < kOrientationBins; ++k) pdf_sum_[k] += other.pdf_sum_[k];
  pdf_n_ += other.pdf_n_;
  n_ += other.n_;
  gap_sum_ += other.gap_sum_;
  pressure_ = other.pressure_;
}

Profiles ProfileAccumulator::result() const {
  Profiles out;
  out.n_samples = n_;
  out.bin_width = n_ ? gap_sum_ / n_ / bins_ : 0.0;
  out.mean_gap = n_ ? gap_sum_ / n_ : 0.0;
  if (pdf_n_ > 0)
    for (double v : pdf_sum_) out.orientation_pdf.push_back(v / static_cast<double>(pdf_n_));
  if (n_ == 0) return out;
  const double P = pressure_;
  for (int k = 0; k < bins_; ++k) {
    // sum_ holds per-sample densities (per unit strip area) summed over samples.
    const double inv = 1.0 / n_;
    const double phi = sum_.area[k] * inv, phib = sum_.area_big[k] * inv;
    const double m = sum_.mass[k];
    const double sxx = (sum_.vir_xx[k] + sum_.kin_xx[k]) * inv / P;
    const double syy = (sum_.vir_yy[k] + sum_.kin_yy[k]) * inv / P;
    const double shear = -(sum_.vir_yx[k] + sum_.kin_xy[k]) * inv / P;
    const double pressure = 0.5 * (sxx + syy);
    out.y.push_back((k + 0.5) * out.bin_width);
    out.phi.push_back(phi);
    out.phi_big.push_back(phib);
    out.phi_small.push_back(phi - phib);
    out.psi_big.push_back(phi > 0 ? phib / phi : 0.0);
    out.vx.push_back(m > 0 ? sum_.m_vx[k] / m : 0.0);
    out.omega_over_rate.push_back(m > 0 ? sum_.m_omega[k] / m : 0.0);  // the mean spin; over the rate below
    out.sxx.push_back(sxx);
    out.syy.push_back(syy);
    out.shear.push_back(shear);
    out.pressure.push_back(pressure);
    out.mu.push_back(pressure > 0 ? shear / pressure : 0.0);
    out.theta_yy.push_back(pressure > 0 ? sum_.kin_yy[k] * inv / P / pressure : 0.0);
    out.z.push_back(sum_.centres[k] > 0 ? sum_.contacts_of_centres[k] / sum_.centres[k] : 0.0);
    // Number-weighted: the mean diameter of the particles centred in the bin
    // (each sample's count and diameter sum as densities, like z).
    out.mean_diameter.push_back(sum_.number_share[k] > 0 ? sum_.diameter_share[k] / sum_.number_share[k] : 0.0);
  }
  // The local shear rate |d vx / dy| of the mean-velocity profile (central
  // differences, one-sided at the ends); the local inertial number
  // I(y) = |gamma_dot(y)| d(y) / sqrt(P(y) / rho), rho = 1, and the mean spin
  // over the local rate.
  const std::size_t nb = out.y.size();
  out.shear_rate.assign(nb, 0.0);
  out.inertial_number.assign(nb, 0.0);
  for (std::size_t k = 0; k < nb; ++k) {
    const std::size_t lo = k ? k - 1 : k, hi = k + 1 < nb ? k + 1 : k;
    if (hi != lo) out.shear_rate[k] = std::abs(out.vx[hi] - out.vx[lo]) / (out.y[hi] - out.y[lo]);
    const double rate = out.shear_rate[k];
    if (out.pressure[k] > 0) out.inertial_number[k] = rate * out.mean_diameter[k] / std::sqrt(out.pressure[k] * P);
    out.omega_over_rate[k] = rate > 0 ? out.omega_over_rate[k] / rate : 0.0;
  }
  return out;
}

void LocalStrain::add(const Snapshot& s, double interval) {
  const auto& p = s.particles;
  const std::size_t bins = strain_.size();
  const double gap = s.walls.gap(), width = gap / static_cast<double>(bins);
  std::vector<double> m(bins, 0.0), mvx(bins, 0.0);
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    const double k = std::floor((p.y[i] - s.walls.y_bottom) / width);
    const std::size_t b = static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(bins - 1)));
    m[b] += p.mass[i];
    mvx[b] += p.mass[i] * p.vx[i];
  }
  for (std::size_t k = 0; k < bins; ++k) {
    const std::size_t lo = k ? k - 1 : k, hi = k + 1 < bins ? k + 1 : k;
    if (hi == lo || !(m[lo] > 0) || !(m[hi] > 0)) continue;
    const double rate = (mvx[hi] / m[hi] - mvx[lo] / m[lo]) / (static_cast<double>(hi - lo) * width);
    strain_[k] += rate * interval;
  }
}

double LocalStrain::slowest_bulk(const ShearWalls& walls, double wall_margin) const {
  const BulkRegion bulk = walls.bulk(wall_margin);
  const double width = walls.gap() / static_cast<double>(strain_.size());
  double slowest = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < strain_.size(); ++k) {
    const double centre = walls.y_bottom + (static_cast<double>(k) + 0.5) * width;
    if (centre < bulk.lo || centre >= bulk.hi) continue;
    const double a = std::abs(strain_[k]);
    if (!(a >= slowest)) slowest = a;  // (NaN at first)
  }
  return slowest;
}

}  // namespace rheo2d
