#include "forces/restoring.hpp"

#include <cstdint>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "forces/gravity.hpp"
#include "lanes.hpp"

namespace rheo2d {

namespace {
// A 0/1 flag as a double by a load, not an integer conversion.
constexpr double kZeroOne[2] = {0.0, 1.0};

Lanes load2(const double* a) {
  Lanes v;
  std::memcpy(&v, a, sizeof v);
  return v;
}
void store2(double* a, Lanes v) { std::memcpy(a, &v, sizeof v); }
// 0 or 1 per lane: whether the centre is in the bulk, as a double (a
// multiplier, so the passes are arithmetic: a mask select is lowered lane by
// lane through integer moves on SSE2).
Lanes in_bulk(const double* y, double lo, double hi) {
  const unsigned a = static_cast<unsigned>(y[0] >= lo) & static_cast<unsigned>(y[0] < hi);
  const unsigned b = static_cast<unsigned>(y[1] >= lo) & static_cast<unsigned>(y[1] < hi);
  return Lanes{kZeroOne[a], kZeroOne[b]};
}
}  // namespace

// Both passes take two particles per register and no branch (species are
// random along the particle order, so a branch on them would mispredict half
// the time): the force must stay a small fraction of a step (~20 ns per
// particle). Counts are summed as doubles (exact below 2^53); every sum runs
// in fixed lanes and a fixed order, so the result is reproducible to the bit.
// The small discs' height sum is the bulk's minus the big ones' (heights are
// O(100) <d>: the difference loses nothing that matters).
RestoringForce harmonic_restoring_force(const ParticleStore& p, const BulkRegion& bulk, double stiffness,
                                        double pressure) {
  const std::size_t n = p.n_flowing;
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const double lo = bulk.lo, hi = bulk.hi;
  const Lanes zero = lane_broadcast<Lanes>(0.0);
  Lanes sum_all[2] = {zero, zero}, sum_big[2] = {zero, zero}, n_in[2] = {zero, zero}, n_big[2] = {zero, zero};
  auto add = [&](std::size_t i, int w) {
    const Lanes big = {kZeroOne[species[i] & 1u], kZeroOne[species[i + 1] & 1u]};
    const Lanes counted = in_bulk(y + i, lo, hi);
    const Lanes yin = load2(y + i) * counted;  // exact: y or 0
    sum_all[w] += yin;
    sum_big[w] += yin * big;
    n_in[w] += counted;
    n_big[w] += counted * big;
  };
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    add(i, 0);
    add(i + 2, 1);
  }
  double all = (sum_all[0][0] + sum_all[0][1]) + (sum_all[1][0] + sum_all[1][1]);
  double big = (sum_big[0][0] + sum_big[0][1]) + (sum_big[1][0] + sum_big[1][1]);
  double count = (n_in[0][0] + n_in[0][1]) + (n_in[1][0] + n_in[1][1]);
  double count_big = (n_big[0][0] + n_big[0][1]) + (n_big[1][0] + n_big[1][1]);
  for (; i < n; ++i) {
    if (!bulk.contains(y[i])) continue;
    all += y[i];
    count += 1;
    if (species[i] & 1u) big += y[i], count_big += 1;
  }
  RestoringForce f;
  f.n_big = count_big;
  f.n_small = count - count_big;
  if (f.n_big == 0 || f.n_small == 0) return f;
  const double y_big = big / f.n_big, y_small = (all - big) / f.n_small;
  f.big = -stiffness * pressure * (y_big - y_small) * count / f.n_big;
  f.small = -f.big * f.n_big / f.n_small;
  return f;
}

void apply_restoring_force(ParticleStore& p, const BulkRegion& bulk, const RestoringForce& f) {
  if (f.big == 0 && f.small == 0) return;
  const std::size_t n = p.n_flowing;
  double* fy = p.fy.data();
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const double by_species[2] = {f.small, f.big};
  const double lo = bulk.lo, hi = bulk.hi;
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {  // + the force or + 0 (exact)
    const Lanes push = {by_species[species[i] & 1u], by_species[species[i + 1] & 1u]};
    store2(fy + i, load2(fy + i) + push * in_bulk(y + i, lo, hi));
  }
  for (; i < n; ++i)
    if (bulk.contains(y[i])) fy[i] += by_species[species[i] & 1u];
}

RestoringField::RestoringField(const RestoringSpec& spec, const GravitySpec& gravity, const ParticleStore& p,
                               int bins, double pressure)
    : kind_(spec.kind), stiffness_(spec.stiffness), pressure_(pressure) {
  double n_big = 0, n_small = 0;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    if (p.species[i] & 1u) {
      if (n_big == 0) m_big_ = p.mass[i];
      n_big += 1;
    } else {
      n_small += 1;
    }
  }
  // F_s = -F_b N_b / N_s; no small discs: nothing to balance against.
  const double balance = n_small > 0 ? -n_big / n_small : 0.0;
  if (kind_ == RestoringKind::profile) {
    if (static_cast<int>(spec.force_big.size()) != bins)
      throw std::invalid_argument("restoring force profile has " + std::to_string(spec.force_big.size()) +
                                  " bins, the scene's profiles " + std::to_string(bins));
    table_.resize(2 * spec.force_big.size());
    for (std::size_t k = 0; k < spec.force_big.size(); ++k) {
      table_[2 * k] = balance * spec.force_big[k];
      table_[2 * k + 1] = spec.force_big[k];
    }
  } else if (kind_ == RestoringKind::test) {
    test_big_ = n_big > 0 ? spec.reduced_force * m_big_ * gravity_magnitude(gravity, pressure) : 0.0;
    test_small_ = balance * test_big_;
    linear_ = gravity.kind == GravityKind::linear;
  }
}

// The profile and test passes run once per step over every flowing particle,
// like the harmonic ones: two particles per register, no branch on species or
// bulk membership. The reported means are sums over the bulk in fixed lanes
// and order (reproducible to the bit).
RestoringForce RestoringField::add(ParticleStore& p, const BulkRegion& bulk, double y_bottom, double gap) const {
  switch (kind_) {
    case RestoringKind::none: return {};
    case RestoringKind::harmonic: {
      const RestoringForce f = harmonic_restoring_force(p, bulk, stiffness_, pressure_);
      apply_restoring_force(p, bulk, f);
      return f;
    }
    case RestoringKind::profile:
    case RestoringKind::test: break;
  }
  const std::size_t n = p.n_flowing;
  double* fy = p.fy.data();
  const double* y = p.y.data();
  const std::uint8_t* species = p.species.data();
  const double lo = bulk.lo, hi = bulk.hi;
  const double per_length = (kind_ == RestoringKind::profile ? static_cast<double>(table_.size() / 2) : 1.0) / gap;
  const double last_bin = static_cast<double>(table_.size() / 2) - 1.0;
  const double by_species[2] = {test_small_, test_big_};
  // The force on particle i, before the bulk multiplier.
  auto force_of = [&](std::size_t i) {
    const unsigned big = species[i] & 1u;
    if (kind_ == RestoringKind::profile) {
      const double k = std::clamp(std::floor((y[i] - y_bottom) * per_length), 0.0, last_bin);
      return table_[2 * static_cast<std::size_t>(k) + big];
    }
    if (!linear_) return by_species[big];
    const double s = std::clamp(1.0 - (y[i] - y_bottom) * per_length, 0.0, 1.0);
    return by_species[big] * s;
  };
  Lanes sum_big = lane_broadcast<Lanes>(0.0), sum_small = sum_big, n_big = sum_big, n_in = sum_big;
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    const Lanes counted = in_bulk(y + i, lo, hi);
    const Lanes big = {kZeroOne[species[i] & 1u], kZeroOne[species[i + 1] & 1u]};
    const Lanes push = Lanes{force_of(i), force_of(i + 1)} * counted;  // the force or 0 (exact)
    store2(fy + i, load2(fy + i) + push);
    sum_big += push * big;
    sum_small += push - push * big;
    n_big += counted * big;
    n_in += counted;
  }
  double total_big = sum_big[0] + sum_big[1], total_small = sum_small[0] + sum_small[1];
  double count_big = n_big[0] + n_big[1], count = n_in[0] + n_in[1];
  for (; i < n; ++i) {
    if (!bulk.contains(y[i])) continue;
    const double f = force_of(i);
    fy[i] += f;
    count += 1;
    if (species[i] & 1u) total_big += f, count_big += 1;
    else total_small += f;
  }
  RestoringForce out;
  out.n_big = count_big;
  out.n_small = count - count_big;
  out.big = count_big > 0 ? total_big / count_big : 0.0;
  out.small = out.n_small > 0 ? total_small / out.n_small : 0.0;
  return out;
}

}  // namespace rheo2d
