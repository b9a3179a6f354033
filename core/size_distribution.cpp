#include "size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace rheo2d {

BidisperseDiameters bidisperse_diameters(const SizeSpec& spec) {
  const double r2 = spec.size_ratio * spec.size_ratio, psi = spec.big_area_fraction;
  BidisperseDiameters d;
  d.number_fraction_big = psi / (psi + r2 * (1.0 - psi));
  d.small = 1.0 / (1.0 + d.number_fraction_big * (spec.size_ratio - 1.0));
  d.big = spec.size_ratio * d.small;
  return d;
}

double smallest_diameter(const SizeSpec& spec) {
  switch (spec.kind) {
    case SizeKind::mono: return 1.0;
    case SizeKind::bidisperse: return bidisperse_diameters(spec).small;
    case SizeKind::flat: return 1.0 - spec.polydispersity;
  }
  return 1.0;
}

double mean_square_diameter(const SizeSpec& spec) {
  switch (spec.kind) {
    case SizeKind::mono: return 1.0;
    case SizeKind::bidisperse: {
      const auto d = bidisperse_diameters(spec);
      return (1 - d.number_fraction_big) * d.small * d.small + d.number_fraction_big * d.big * d.big;
    }
    case SizeKind::flat: return 1.0 + spec.polydispersity * spec.polydispersity / 3.0;  // uniform on 1 +- p
  }
  return 1.0;
}

double nominal_gap(const SizeSpec& spec, int n, double lx, double phi) {
  return n * 0.25 * std::numbers::pi * mean_square_diameter(spec) / (lx * phi);
}

double largest_diameter(const SizeSpec& spec) {
  switch (spec.kind) {
    case SizeKind::mono: return 1.0;
    case SizeKind::bidisperse: return bidisperse_diameters(spec).big;
    case SizeKind::flat: return 1.0 + spec.polydispersity;
  }
  return 1.0;
}

SemiAxes semi_axes(const SizeSpec& spec, double d) {
  if (spec.shape == ParticleShape::disc) return {0.5 * d, 0.5 * d};
  const double root = std::sqrt(spec.aspect_ratio);
  return {0.5 * d * root, 0.5 * d / root};
}

double largest_bounding_diameter(const SizeSpec& spec) { return 2.0 * semi_axes(spec, largest_diameter(spec)).a; }

namespace {
// One draw from the distribution (walls use this; flowing bidisperse uses exact counts).
double draw_one(const SizeSpec& spec, RandomStream& rng, std::uint8_t& species) {
  species = 0;
  switch (spec.kind) {
    case SizeKind::mono: return 1.0;
    case SizeKind::bidisperse: {
      const auto d = bidisperse_diameters(spec);
      if (rng.uniform() < d.number_fraction_big) {
        species = 1;
        return d.big;
      }
      return d.small;
    }
    case SizeKind::flat: return rng.uniform(1.0 - spec.polydispersity, 1.0 + spec.polydispersity);
  }
  return 1.0;
}
}  // namespace

SizeDraw draw_flowing_sizes(const SizeSpec& spec, int n, RandomStream& rng) {
  SizeDraw out;
  out.diameter.resize(n);
  out.species.assign(n, 0);
  if (spec.kind == SizeKind::bidisperse) {
    const auto d = bidisperse_diameters(spec);
    const int n_big = static_cast<int>(std::lround(d.number_fraction_big * n));
    for (int i = 0; i < n; ++i) out.species[i] = i < n_big ? 1 : 0;
    // Fisher-Yates with our own stream (std::shuffle is not reproducible across libraries).
    for (int i = n - 1; i > 0; --i) std::swap(out.species[i], out.species[rng.below(i + 1)]);
    for (int i = 0; i < n; ++i) out.diameter[i] = out.species[i] ? d.big : d.small;
  } else {
    std::uint8_t s;
    for (int i = 0; i < n; ++i) out.diameter[i] = draw_one(spec, rng, s);
  }
  const double mean = std::accumulate(out.diameter.begin(), out.diameter.end(), 0.0) / n;
  for (auto& d : out.diameter) d /= mean;
  return out;
}

SizeDraw draw_wall_row(const SizeSpec& spec, double length, RandomStream& rng) {
  SizeDraw out;
  double total = 0;
  while (total < length) {
    std::uint8_t s;
    const double d = draw_one(spec, rng, s);
    out.diameter.push_back(d);
    out.species.push_back(s);
    total += d;
  }
  // Drop the last one if that brings the sum closer to the length.
  if (out.diameter.size() > 3 && total - length > 0.5 * out.diameter.back()) {
    total -= out.diameter.back();
    out.diameter.pop_back();
    out.species.pop_back();
  }
  for (auto& d : out.diameter) d *= length / total;
  return out;
}

}  // namespace rheo2d
