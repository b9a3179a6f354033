// The particle stress of a dilute sheared suspension under this drag model
// (PHYSICS.md section 3: Stokes drag relative to the imposed flow, no
// hydrodynamic interactions) against its exact dilute limit, derived here.
//
// Rigid frictionless discs (diameter d, drag K_F = 3 pi eta_f each) in
// u_inf = gamma_dot y x_hat move affinely until they touch. A pair at contact,
// r = x_i - x_j = d (cos t, sin t), approaches at the radial rate
// v_r = gamma_dot d sin t cos t (< 0 for t in (90, 180) degrees and its
// opposite); the contact force cancels it, f = -K_F v_r / 2 (two mobilities
// 1/K_F in series), and the pair slides round the circle at
// dt/dt = -gamma_dot sin^2 t until it leaves at t = 90 degrees. Pairs arrive
// from a uniform upstream density n with angular flux n gamma_dot d^2 |sin t cos t|,
// so the number of partners in contact per radian, flux / |dt/dt|, is
// lambda = n d^2 / 2 on the whole arc. Summing r (x) f over contacts,
//   sigma_xy = n^2 d^4 K_F gamma_dot pi / 64 = (3/4) phi^2 eta_f gamma_dot,
//   P_p      = n^2 d^4 K_F gamma_dot / 16   = (3/pi) phi^2 eta_f gamma_dot,
// with n = 4 phi / (pi d^2). The particle stress vanishes as phi^2 (binary
// collisions); three-body encounters add O(phi^3).
//
// The simulation: discs in a periodic-x strip with no walls (a wall would add
// its own collisions), stress from the contact virial over a central band,
// after a strain of 5 (steady pair distribution: a pair takes a strain ~ 1 to
// slide off). Noise: ~N phi strain collisions are averaged over; tolerances
// are given with the assertions.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "contact/contact_law.hpp"
#include "integrators/overdamped.hpp"
#include "integrators/velocity_verlet.hpp"
#include "observables/measure.hpp"
#include "pair_system.hpp"
#include "random.hpp"
#include "stability.hpp"

namespace rheo2d {
namespace {

constexpr double kPi = std::numbers::pi;

struct DiluteResult {
  double phi, shear, pressure;  // band averages, in eta_f gamma_dot
  double shear_err;
};

DiluteResult run_dilute(double phi, double lx, std::uint64_t seed) {
  const double height = 120, band_lo = 20, band_hi = 100, kn = 1e3, rate = 1.0;
  const StokesDragParams fluid{1.0, DragScaling::source};
  const int n = static_cast<int>(std::lround(phi * lx * height / (kPi / 4)));
  // Random sequential placement without overlap (cheap at these densities).
  RandomStream rng(seed);
  PairSystem s;
  s.reorder_every = 0;
  s.box = Box(lx);
  s.p.resize(n);
  s.p.n_flowing = n;
  s.list = VerletList(0.3);
  for (int i = 0; i < n;) {
    const double x = rng.uniform(0.0, lx), y = rng.uniform(0.0, height);
    bool free = true;
    for (int j = 0; j < i && free; ++j) {
      const double dx = s.box.nearest(x - s.p.x[j]), dy = y - s.p.y[j];
      free = dx * dx + dy * dy > 1.0;
    }
    if (!free) continue;
    s.p.x[i] = x;
    s.p.y[i] = y;
    s.p.radius[i] = 0.5;
    s.p.mass[i] = kPi / 4;
    s.p.inv_mass[i] = 4 / kPi;
    s.p.inv_inertia[i] = 2 / (s.p.mass[i] * 0.25);
    s.p.id[i] = static_cast<std::uint32_t>(i);
    ++i;
  }
  ContactSpec spec;
  spec.kn_over_P = kn;
  spec.restitution = 1.0;
  spec.friction = 0.0;
  const DiscDrag drag = DiscDrag::make(fluid, 1.0);
  const double dt = 0.05 * drag.force_coeff / kn;
  const AnyContactLaw law = select_contact_law(spec, 1.0);
  const StepContext ctx{dt};
  const auto& frictionless = std::get<FrictionlessDiscs>(law);
  const ImposedShearFlow flow{rate, 0.5 * height};

  double strain = 0;
  std::vector<ContactRecord> contacts;
  auto forces = [&](bool record) {
    s.zero_forces();
    contacts.clear();
    if (record)
      s.add_contact_forces(frictionless, ctx, ContactRecorder{&contacts});
    else
      s.add_contact_forces(frictionless, ctx);
  };
  s.rebuild(strain, flow.y_bottom, false);
  forces(false);
  const int per_sample = static_cast<int>(std::lround(0.05 / (rate * dt)));
  const int samples = static_cast<int>(std::lround(35.0 / 0.05));
  std::vector<double> shear, pressure;
  const double area = lx * (band_hi - band_lo);
  for (int k = 0; k < samples; ++k) {
    for (int step = 0; step < per_sample; ++step) {
      overdamped_velocities(s.p, flow, fluid);
      drift(s.p, s.box, dt);
      strain += rate * dt;
      s.rebuild_if_needed(strain, flow.y_bottom, false);
      forces(step == per_sample - 1);
    }
    if (strain < 5.0) continue;
    double sxy = 0, tr = 0;
    for (const auto& c : contacts) {
      const double yi = s.p.y[c.i], yj = yi - c.ry;
      if (std::min(yi, yj) < band_lo || std::max(yi, yj) > band_hi) continue;
      sxy += -c.ry * c.fx;
      tr += c.rx * c.fx + c.ry * c.fy;
    }
    shear.push_back(sxy / area);
    pressure.push_back(0.5 * tr / area);
  }
  double ms = 0, mp = 0;
  for (std::size_t k = 0; k < shear.size(); ++k) {
    ms += shear[k] / shear.size();
    mp += pressure[k] / shear.size();
  }
  // Error from 10 blocks of strain 3 each (longer than a pair's contact time).
  const std::size_t nb = 10, len = shear.size() / nb;
  double var = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    double m = 0;
    for (std::size_t k = b * len; k < (b + 1) * len; ++k) m += shear[k] / len;
    var += (m - ms) * (m - ms) / (nb - 1);
  }
  return {static_cast<double>(n) * kPi / 4 / (lx * height), ms, mp, std::sqrt(var / nb)};
}

// Mean and standard error over replicas of x.*field / phi^2.
std::pair<double, double> over_phi_squared(const std::vector<DiluteResult>& xs, double DiluteResult::*field) {
  double m = 0, m2 = 0;
  for (const auto& x : xs) {
    const double v = x.*field / (x.phi * x.phi);
    m += v / xs.size();
    m2 += v * v / xs.size();
  }
  return {m, std::sqrt((m2 - m * m) / (xs.size() - 1))};
}

// Measured (8 replicas each, strain 30): sigma_xy / (phi^2 eta_f gamma_dot)
// = 0.742 +- 0.030 at phi = 0.02 and 0.684 +- 0.021 at 0.04, P / (...) =
// 0.96 and 0.88 (exact 0.955): the O(phi^3) three-body term lowers both by
// about 2 phi relative. Asserted: at phi = 0.02, where that term is within
// the noise, both within 3 standard errors of the exact values; the
// extrapolation 2 c(0.02) - c(0.04) to phi = 0 likewise; and the stress grows
// as phi^2 (ratio 4 for a doubled phi, not 2 or 8) within the bias and noise.
// A drag off by a factor 2, a missing mobility factor or a wrong virial sign
// fails all of them.
TEST(DiluteSuspension, ParticleStressVanishesAsThreeQuartersPhiSquared) {
  // Widths for about the same number of collisions (N phi) at both densities.
  const std::vector<double> phis = {0.02, 0.04}, widths = {320, 160};
  const std::size_t replicas = 8;
  std::vector<DiluteResult> res(phis.size() * replicas);
  tbb::parallel_for(std::size_t(0), res.size(), [&](std::size_t k) {
    res[k] = run_dilute(phis[k / replicas], widths[k / replicas], 3 + k);
  });
  const std::vector<DiluteResult> lo(res.begin(), res.begin() + replicas), hi(res.begin() + replicas, res.end());
  const auto [c_lo, e_lo] = over_phi_squared(lo, &DiluteResult::shear);
  const auto [c_hi, e_hi] = over_phi_squared(hi, &DiluteResult::shear);
  const auto [p_lo, ep_lo] = over_phi_squared(lo, &DiluteResult::pressure);
  std::printf("sigma_xy/(phi^2 eta_f gd) = %.3f +- %.3f at phi = 0.02, %.3f +- %.3f at 0.04 (exact 0.75)\n", c_lo, e_lo,
              c_hi, e_hi);
  std::printf("P/(phi^2 eta_f gd) = %.3f +- %.3f at phi = 0.02 (exact %.3f)\n", p_lo, ep_lo, 3 / kPi);
  EXPECT_NEAR(c_lo, 0.75, 3 * e_lo);
  EXPECT_NEAR(p_lo, 3 / kPi, 3 * ep_lo);
  const double c0 = 2 * c_lo - c_hi, e0 = std::sqrt(4 * e_lo * e_lo + e_hi * e_hi);
  EXPECT_NEAR(c0, 0.75, 3 * e0) << "extrapolated to phi = 0";
  const double ratio = (c_hi * 0.04 * 0.04) / (c_lo * 0.02 * 0.02);
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 4.6);
}

}  // namespace
}  // namespace rheo2d
