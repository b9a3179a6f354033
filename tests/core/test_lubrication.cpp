// Lubrication (PHYSICS.md §3) against the formulas written out here: the pair
// forces and torques from the surface-point velocities built by hand from
// v + omega z x a; the resistance matrix against the explicit forces and the
// drag law at arbitrary velocities (one definition in both places), its
// symmetry, definiteness and rigid-translation null space; the solved
// velocities against force and torque balance evaluated independently; the
// warm start; and the explicit step bound against a Verlet pair integration.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fluid/lubrication.hpp"
#include "fluid/resistance_solver.hpp"
#include "fluid/stokes_drag.hpp"
#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

using V2 = Eigen::Vector2d;

double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }
V2 z_cross(const V2& a) { return {-a.y(), a.x()}; }

// A half list from explicit (i, j) pairs, in any order of i.
PairList list_of(std::size_t n, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  PairList l;
  l.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [a, b] : pairs)
      if (a == i) l.neighbor.push_back(b);
    l.offset[i + 1] = static_cast<std::uint32_t>(l.neighbor.size());
  }
  return l;
}

// PHYSICS §3 written out for one pair: force on i and the two torques.
struct PairExpect {
  V2 force_i;
  double torque_i, torque_j;
};
PairExpect expected_pair(const LubricationParams& lp, V2 xi, V2 xj, double ri, double rj, V2 vi,
                         V2 vj, double wi, double wj) {
  const double di = 2 * ri, dj = 2 * rj, dij = 2 * di * dj / (di + dj);
  const V2 n = (xi - xj).normalized(), t(-n.y(), n.x());
  const double h = std::max((xi - xj).norm() - ri - rj, 0.0);
  const double delta = lp.regularisation;
  if (std::log(dij / (2 * (h + delta))) <= 0) return {V2::Zero(), 0, 0};
  const V2 ai = -ri * n, aj = rj * n;  // facing surface points from each centre
  const V2 du = (vi + wi * z_cross(ai)) - (vj + wj * z_cross(aj));
  const V2 fn = -(3.0 / 8) * kPi * lp.eta_f * dij * du.dot(n) / (h + delta) * n;
  const V2 ft = -0.5 * kPi * lp.eta_f * std::log(dij / (2 * (h + delta))) * du.dot(t) * t;
  return {fn + ft, cross(ai, ft), cross(aj, -ft)};
}

struct Record {
  std::uint32_t i, j;
  double rx, ry, fx, fy;
};

// Two flowing discs: j at (10, 5), i at gap `gap` along the angle `angle`.
struct Pair2 {
  ParticleStore p;
  Box box{20.0};
  PairList list;
};
Pair2 two(double ri, double rj, double gap, double angle) {
  Pair2 s;
  s.p.resize(2);
  s.p.n_flowing = 2;
  const V2 n(std::cos(angle), std::sin(angle)), xj(10, 5), xi = xj + (ri + rj + gap) * n;
  set_disc(s.p, 0, xi.x(), xi.y(), ri);
  set_disc(s.p, 1, xj.x(), xj.y(), rj);
  s.list = list_of(2, {{0, 1}});
  return s;
}
V2 pos(const ParticleStore& p, std::size_t i) { return {p.x[i], p.y[i]}; }
V2 vel(const ParticleStore& p, std::size_t i) { return {p.vx[i], p.vy[i]}; }
V2 force(const ParticleStore& p, std::size_t i) { return {p.fx[i], p.fy[i]}; }
void set_vel(ParticleStore& p, std::size_t i, V2 v, double w) {
  p.vx[i] = v.x();
  p.vy[i] = v.y();
  p.omega[i] = w;
}
void zero_forces(ParticleStore& p) {
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.torque.begin(), p.torque.end(), 0.0);
}

// ---------------------------------------------------------------------------
// Pair forces

TEST(LubricationPairForces, HeadOnApproachMatchesTheNormalFormula) {
  const LubricationParams lp{1.3, 0.04};
  int checked = 0;
  for (auto [ri, rj] : std::vector<std::pair<double, double>>{{0.6, 0.4}, {0.5, 0.5}, {0.3, 0.9}})
    for (double gap : {0.0, 0.02, 0.1, 0.3})
      for (double angle : {0.0, 0.7, 2.5, -1.9}) {
        auto s = two(ri, rj, gap, angle);
        const V2 n(std::cos(angle), std::sin(angle));
        set_vel(s.p, 0, -0.3 * n, 0);
        set_vel(s.p, 1, 0.5 * n, 0);
        // Forces accumulate onto what is there.
        s.p.fx[0] = 0.25;
        s.p.torque[1] = -0.5;
        std::vector<Record> seen;
        add_lubrication_forces(
            s.p, s.box, s.list, lp,
            [&](std::uint32_t i, std::uint32_t j, double rx, double ry, double fx, double fy) {
              seen.push_back({i, j, rx, ry, fx, fy});
            });
        const double dij = 2 * (2 * ri) * (2 * rj) / (2 * ri + 2 * rj);
        // The gap as stored: recovering it from the centres costs ~1e-15 absolute.
        const double h = std::max((pos(s.p, 0) - pos(s.p, 1)).norm() - ri - rj, 0.0);
        EXPECT_NEAR(h, gap, 1e-14);
        const V2 expect = -(3.0 / 8) * kPi * lp.eta_f * dij * (-0.8) / (h + lp.regularisation) * n;
        const V2 fi(s.p.fx[0] - 0.25, s.p.fy[0]), fj = force(s.p, 1);
        const double tol = 1e-14 * expect.norm();
        EXPECT_LE((fi - expect).norm(), tol) << ri << " " << rj << " " << gap << " " << angle;
        EXPECT_LE((fj + expect).norm(), tol);
        // Head-on: no tangential slip, so no torques.
        EXPECT_LE(std::abs(s.p.torque[0]), tol);
        EXPECT_LE(std::abs(s.p.torque[1] + 0.5), tol);
        ASSERT_EQ(seen.size(), 1u);
        EXPECT_EQ(seen[0].i, 0u);
        EXPECT_EQ(seen[0].j, 1u);
        EXPECT_NEAR(seen[0].rx, (ri + rj + gap) * n.x(), 1e-14);
        EXPECT_NEAR(seen[0].ry, (ri + rj + gap) * n.y(), 1e-14);
        EXPECT_LE((V2(seen[0].fx, seen[0].fy) - expect).norm(), tol);
        ++checked;
      }
  EXPECT_EQ(checked, 48);
}

TEST(LubricationPairForces, SlidingPairMatchesTheTangentialFormulaAndTorques) {
  const LubricationParams lp{0.9, 0.05};
  RandomStream rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const double ri = rng.uniform(0.3, 0.7), rj = rng.uniform(0.3, 0.7);
    const double dij = 4 * ri * rj / (ri + rj), hmax = dij / 2 - lp.regularisation;
    const double gap = rng.uniform(0.0, 0.95 * hmax), angle = rng.uniform(-kPi, kPi);
    auto s = two(ri, rj, gap, angle);
    const V2 vi(rng.uniform(-1, 1), rng.uniform(-1, 1)), vj(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double wi = rng.uniform(-2, 2), wj = rng.uniform(-2, 2);
    set_vel(s.p, 0, vi, wi);
    set_vel(s.p, 1, vj, wj);
    add_lubrication_forces(s.p, s.box, s.list, lp);
    const auto e = expected_pair(lp, pos(s.p, 0), pos(s.p, 1), ri, rj, vi, vj, wi, wj);
    const double scale = e.force_i.norm() + std::abs(e.torque_i) + 1e-3;
    EXPECT_LE((force(s.p, 0) - e.force_i).norm(), 1e-13 * scale) << trial;
    EXPECT_LE((force(s.p, 1) + e.force_i).norm(), 1e-13 * scale) << trial;
    EXPECT_NEAR(s.p.torque[0], e.torque_i, 1e-13 * scale) << trial;
    EXPECT_NEAR(s.p.torque[1], e.torque_j, 1e-13 * scale) << trial;
  }
  // A pure spin pair: equal co-rotation slides the facing surfaces past each
  // other (tangential force, equal torques resisting both spins); counter-rotation
  // like gears does not.
  auto s = two(0.5, 0.5, 0.05, 0.0);
  set_vel(s.p, 0, V2::Zero(), 1.0);
  set_vel(s.p, 1, V2::Zero(), 1.0);
  add_lubrication_forces(s.p, s.box, s.list, lp);
  EXPECT_LT(s.p.torque[0], 0);
  EXPECT_DOUBLE_EQ(s.p.torque[0], s.p.torque[1]);
  zero_forces(s.p);
  set_vel(s.p, 1, V2::Zero(), -1.0);
  add_lubrication_forces(s.p, s.box, s.list, lp);
  EXPECT_EQ(s.p.torque[0], 0.0);
  EXPECT_EQ(s.p.fy[0], 0.0);
}

TEST(LubricationPairForces, CutOffAtTheRangeAndSaturatedInContact) {
  const LubricationParams lp{1.1, 0.05};
  const double ri = 0.6, rj = 0.4, dij = 0.96, hmax = dij / 2 - lp.regularisation;
  const V2 vi(-0.4, 0.3), vj(0.2, -0.1);
  const double wi = 0.7, wj = -1.3;
  auto forces_at = [&](double gap) {
    auto s = two(ri, rj, gap, 0.3);
    set_vel(s.p, 0, vi, wi);
    set_vel(s.p, 1, vj, wj);
    int calls = 0;
    add_lubrication_forces(
        s.p, s.box, s.list, lp,
        [&](std::uint32_t, std::uint32_t, double, double, double, double) { ++calls; });
    return std::pair{s, calls};
  };
  // Beyond h_max: nothing at all.
  for (double gap : {hmax * (1 + 1e-9), hmax + 0.1, 3.0}) {
    const auto [s, calls] = forces_at(gap);
    EXPECT_EQ(calls, 0) << gap;
    EXPECT_EQ(s.p.fx[0], 0.0);
    EXPECT_EQ(s.p.fy[0], 0.0);
    EXPECT_EQ(s.p.torque[0], 0.0);
  }
  // Just inside: the tangential part has gone to zero, the normal part has
  // not (the documented discontinuity): c_n = (3/8) pi eta d_ij / (d_ij / 2).
  {
    const auto [s, calls] = forces_at(hmax * (1 - 1e-7));
    EXPECT_EQ(calls, 1);
    const V2 n(std::cos(0.3), std::sin(0.3)), t(-n.y(), n.x());
    const double un = (vi - vj).dot(n);
    EXPECT_NEAR(force(s.p, 0).dot(n), -0.75 * kPi * lp.eta_f * un, 1e-6 * std::abs(un));
    EXPECT_LE(std::abs(force(s.p, 0).dot(t)), 1e-5);
    EXPECT_LE(std::abs(s.p.torque[0]), 1e-5);
  }
  // Overlapping: saturated at the h = 0 values, lever arms still r_i, r_j.
  const auto at_contact = forces_at(0.0).first;
  for (double gap : {-0.01, -0.05, -0.2}) {
    const auto [s, calls] = forces_at(gap);
    EXPECT_EQ(calls, 1);
    auto e = expected_pair(lp, pos(s.p, 0), pos(s.p, 1), ri, rj, vi, vj, wi, wj);  // clamps h
    EXPECT_LE((force(s.p, 0) - e.force_i).norm(), 1e-13 * e.force_i.norm()) << gap;
    EXPECT_NEAR(s.p.torque[0], e.torque_i, 1e-13 * e.force_i.norm());
    EXPECT_NEAR(s.p.torque[1], e.torque_j, 1e-13 * e.force_i.norm());
    // Same magnitudes as at contact (the direction is the same too).
    EXPECT_NEAR(force(s.p, 0).norm(), force(at_contact.p, 0).norm(), 1e-13 * e.force_i.norm());
  }
  // The resistances directly: the saturated maxima, zero at and beyond h_max.
  const auto c0 = lubrication_resistance(lp, 1.2, 0.8, -0.3);
  EXPECT_NEAR(c0.normal, 0.375 * kPi * lp.eta_f * dij / lp.regularisation, 1e-13);
  EXPECT_NEAR(c0.tangential, 0.5 * kPi * lp.eta_f * std::log(dij / (2 * lp.regularisation)), 1e-13);
  const auto cmax = lubrication_resistance(lp, 1.2, 0.8, hmax * (1 + 1e-12));
  EXPECT_EQ(cmax.normal, 0.0);
  EXPECT_EQ(cmax.tangential, 0.0);
  // Discs too small for any range (d_ij / 2 <= delta) never interact.
  EXPECT_EQ(lubrication_resistance(lp, 0.09, 0.09, -0.05).normal, 0.0);
  EXPECT_EQ(lubrication_resistance(lp, 0.09, 0.09, -0.05).tangential, 0.0);
}

TEST(LubricationPairForces, ReachCoversEveryInteractingPair) {
  const LubricationParams lp{1.0, 0.05};
  EXPECT_DOUBLE_EQ(lubrication_reach(lp, 1.0), 0.45);
  EXPECT_DOUBLE_EQ(lubrication_reach(lp, 1.4), 0.65);
  EXPECT_EQ(lubrication_reach(lp, 0.08), 0.0);  // clamped
  RandomStream rng(5);
  const double dmax = 1.4, reach = lubrication_reach(lp, dmax);
  int interacting = 0;
  for (int k = 0; k < 2000; ++k) {
    const double di = rng.uniform(0.6, dmax), dj = rng.uniform(0.6, dmax);
    const double gap = rng.uniform(-0.1, 1.0);
    if (lubrication_resistance(lp, di, dj, gap).normal > 0) {
      EXPECT_LT(gap, reach);
      ++interacting;
    }
  }
  EXPECT_GT(interacting, 500);
  // Not loose: two discs of the largest diameter interact right up to it.
  EXPECT_GT(lubrication_resistance(lp, dmax, dmax, reach * (1 - 1e-9)).normal, 0.0);
}

// A flowing disc with a moving wall partner obeys the same formula (the wall's
// stored velocity counts; its infinite mass does not), and listing every pair
// the other way round (i <-> j, as a half list built in cell order may) changes
// no particle's force or torque.
TEST(LubricationPairForces, SwapSymmetryAndWallPartners) {
  const LubricationParams lp{1.2, 0.05};
  ParticleStore p;
  p.resize(3);
  p.n_flowing = 2;
  p.n_bottom = 1;
  set_disc(p, 0, 5.0, 5.0, 0.5);
  set_disc(p, 1, 5.0 + 1.05, 5.1, 0.45);
  set_wall_disc(p, 2, 4.9, 5.0 - 1.02, 0.5);
  set_vel(p, 0, {0.3, -0.2}, 0.4);
  set_vel(p, 1, {-0.5, 0.1}, -0.8);
  set_vel(p, 2, {1.5, 0.0}, 0.3);
  const Box box(12.0);

  auto run = [&](const PairList& l, std::vector<Record>& seen) {
    ParticleStore q = p;
    add_lubrication_forces(
        q, box, l, lp,
        [&](std::uint32_t i, std::uint32_t j, double rx, double ry, double fx, double fy) {
          seen.push_back({i, j, rx, ry, fx, fy});
        });
    return q;
  };
  std::vector<Record> sa, sb;
  const auto a = run(list_of(3, {{0, 1}, {0, 2}}), sa);
  const auto b = run(list_of(3, {{1, 0}, {2, 0}}), sb);
  for (std::size_t i = 0; i < 3; ++i) {
    const double scale = force(a, i).norm() + std::abs(a.torque[i]);
    EXPECT_LE((force(a, i) - force(b, i)).norm(), 1e-14 * scale) << i;
    EXPECT_NEAR(a.torque[i], b.torque[i], 1e-14 * scale) << i;
    EXPECT_GT(scale, 0.1) << i;
  }
  ASSERT_EQ(sa.size(), 2u);
  ASSERT_EQ(sb.size(), 2u);
  for (const auto& ra : sa) {
    const auto it = std::find_if(sb.begin(), sb.end(),
                                 [&](const Record& r) { return r.i == ra.j && r.j == ra.i; });
    ASSERT_NE(it, sb.end());
    EXPECT_NEAR(it->rx, -ra.rx, 1e-14);
    EXPECT_NEAR(it->ry, -ra.ry, 1e-14);
    EXPECT_NEAR(it->fx, -ra.fx, 1e-14 * std::hypot(ra.fx, ra.fy));
    EXPECT_NEAR(it->fy, -ra.fy, 1e-14 * std::hypot(ra.fx, ra.fy));
  }
  // Disc 0 against both partners, from the formula; the wall takes the reaction.
  const auto e01 =
      expected_pair(lp, pos(p, 0), pos(p, 1), 0.5, 0.45, vel(p, 0), vel(p, 1), 0.4, -0.8);
  const auto e02 =
      expected_pair(lp, pos(p, 0), pos(p, 2), 0.5, 0.5, vel(p, 0), vel(p, 2), 0.4, 0.3);
  EXPECT_GT(e02.force_i.norm(), 0.1);
  const double tol = 1e-14 * (e01.force_i.norm() + e02.force_i.norm());
  EXPECT_LE((force(a, 0) - e01.force_i - e02.force_i).norm(), tol);
  EXPECT_NEAR(a.torque[0], e01.torque_i + e02.torque_i, tol);
  EXPECT_LE((force(a, 2) + e02.force_i).norm(), tol);
  EXPECT_NEAR(a.torque[2], e02.torque_j, tol);
}

TEST(LubricationPairForces, RejectsInvalidParameters) {
  EXPECT_NO_THROW(validate(LubricationParams{}));
  EXPECT_THROW(validate(LubricationParams{1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(validate(LubricationParams{-1.0, 0.05}), std::invalid_argument);
  EXPECT_THROW(validate(LubricationParams{std::nan(""), 0.05}), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Resistance system

// A small dense packing between wall rows, spacing 1.05 and d in [0.945, 1.155]: gaps
// in (-0.105, 0.105), so overlaps and open gaps both occur; random flowing and wall
// velocities and random other loads.
struct System {
  ParticleStore p;
  Box box{1.0};
  PairList list;
  ImposedShearFlow flow{0.7, 0.0};
  StokesDragParams drag{0.8, DragScaling::diameter};
  LubricationParams lub{1.3, 0.05};
};
System make_system(int nx, int ny, std::uint64_t seed, bool walls = true) {
  PackingSpec spec;
  spec.nx = nx;
  spec.ny = ny;
  spec.spacing = 1.05;
  spec.poly = 0.1;
  spec.seed = seed;
  auto ps = make_packing(spec);
  System s;
  s.box = ps.box;
  if (walls) {
    s.p = ps.p;
  } else {
    s.p.resize(ps.p.n_flowing);
    s.p.n_flowing = ps.p.n_flowing;
    for (std::size_t i = 0; i < s.p.size(); ++i)
      set_disc(s.p, i, ps.p.x[i], ps.p.y[i], ps.p.radius[i]);
  }
  RandomStream rng(seed + 100);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    set_vel(s.p, i, {rng.uniform(-1, 1), rng.uniform(-1, 1)}, rng.uniform(-1, 1));
    if (i < s.p.n_flowing) {
      s.p.fx[i] = rng.uniform(-2, 2);
      s.p.fy[i] = rng.uniform(-2, 2);
      s.p.torque[i] = rng.uniform(-1, 1);
    }
  }
  const double dmax = 2 * *std::max_element(s.p.radius.begin(), s.p.radius.end());
  s.list = brute_force_pairs(s.p, s.box, lubrication_reach(s.lub, dmax) + 0.2);
  return s;
}

// The drag law written from PHYSICS (diameter scaling: K_F = 3 pi eta d).
struct Drag {
  double kf, kt;
};
Drag drag_of(const System& s, std::size_t i) {
  const double d = 2 * s.p.radius[i];
  const double size = s.drag.scaling == DragScaling::diameter ? d : 1.0;
  return {3 * kPi * s.drag.eta_f * size, kPi * s.drag.eta_f * d * d};
}

// D (U_inf - U) + F_lub(U) + F_other per unknown, with F_lub from the explicit loop.
Eigen::VectorXd force_balance(const System& s) {
  ParticleStore q = s.p;
  zero_forces(q);
  add_lubrication_forces(q, s.box, s.list, s.lub);
  Eigen::VectorXd r(3 * s.p.n_flowing);
  for (std::size_t i = 0; i < s.p.n_flowing; ++i) {
    const auto [kf, kt] = drag_of(s, i);
    const double ux = s.flow.shear_rate * (s.p.y[i] - s.flow.y_bottom),
                 w = -0.5 * s.flow.shear_rate;
    r[3 * i] = kf * (ux - s.p.vx[i]) + q.fx[i] + s.p.fx[i];
    r[3 * i + 1] = kf * (0.0 - s.p.vy[i]) + q.fy[i] + s.p.fy[i];
    r[3 * i + 2] = kt * (w - s.p.omega[i]) + q.torque[i] + s.p.torque[i];
  }
  return r;
}

Eigen::VectorXd velocities(const ParticleStore& p) {
  Eigen::VectorXd u(3 * p.n_flowing);
  for (std::size_t i = 0; i < p.n_flowing; ++i) u.segment<3>(3 * i) << p.vx[i], p.vy[i], p.omega[i];
  return u;
}

// Pairs with gap < d_ij/2 - delta, counted from the definition.
std::size_t count_in_range(const System& s, bool with_wall) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    for (std::size_t j = i + 1; j < s.p.size(); ++j) {
      if (j >= s.p.n_flowing && i >= s.p.n_flowing) continue;
      if (with_wall != (j >= s.p.n_flowing)) continue;
      const double dx = min_image(s.p.x[i] - s.p.x[j], s.box.lx), dy = s.p.y[i] - s.p.y[j];
      const double ri = s.p.radius[i], rj = s.p.radius[j], dij = 4 * ri * rj / (ri + rj);
      if (std::max(std::hypot(dx, dy) - ri - rj, 0.0) < dij / 2 - s.lub.regularisation) ++n;
    }
  return n;
}

// A U - b = -(D (U_inf - U) + F_lub(U) + F_other) at arbitrary U: A and b carry
// the same lubrication (flowing pairs and moving-wall couplings alike) as the
// explicit forces, and the drag and loads of the balance.
TEST(LubricationResistanceSystem, MatrixMatchesTheExplicitForces) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto s = make_system(5, 4, seed);
    ResistanceSolver solver;
    solver.assemble(s.p, s.box, s.list, s.flow, s.drag, s.lub);
    const std::size_t ff = count_in_range(s, false), fw = count_in_range(s, true);
    EXPECT_GT(ff, 20u);
    EXPECT_GT(fw, 5u);
    EXPECT_EQ(solver.lubricated_pairs(), ff + fw);
    const Eigen::VectorXd residual = solver.matrix() * velocities(s.p) - solver.rhs();
    const Eigen::VectorXd balance = force_balance(s);
    const double scale = solver.rhs().lpNorm<Eigen::Infinity>() +
                         (Eigen::MatrixXd(solver.matrix()).cwiseAbs().rowwise().sum().maxCoeff());
    EXPECT_LE((residual + balance).lpNorm<Eigen::Infinity>(), 1e-13 * scale) << seed;
    EXPECT_GT(balance.lpNorm<Eigen::Infinity>(), 1.0);  // not trivially balanced
  }
}

TEST(LubricationResistanceSystem, IsSymmetricPositiveDefinite) {
  for (bool walls : {true, false}) {
    const auto s = make_system(4, 3, 7, walls);
    ResistanceSolver solver;
    solver.assemble(s.p, s.box, s.list, s.flow, s.drag, s.lub);
    const Eigen::MatrixXd a(solver.matrix());
    const double amax = a.cwiseAbs().maxCoeff();
    EXPECT_LE((a - a.transpose()).cwiseAbs().maxCoeff(), 1e-15 * amax);
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(a.rows(), a.cols());
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < s.p.n_flowing; ++i) {
      const auto [kf, kt] = drag_of(s, i);
      d(3 * i, 3 * i) = d(3 * i + 1, 3 * i + 1) = kf;
      d(3 * i + 2, 3 * i + 2) = kt;
      dmin = std::min({dmin, kf, kt});
    }
    // A = D + L with L positive semi-definite, so lambda_min(A) >= min(D).
    const Eigen::MatrixXd l = a - d;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ea(a), el(l);
    EXPECT_GT(ea.eigenvalues().minCoeff(), dmin * (1 - 1e-12));
    EXPECT_GT(el.eigenvalues().minCoeff(), -1e-12 * amax);
    EXPECT_GT(el.eigenvalues().maxCoeff(), 10 * dmin);  // lubrication is really there
    if (!walls) {
      // Lubrication resists relative motion only: a uniform translation is free.
      for (int c = 0; c < 2; ++c) {
        Eigen::VectorXd shift = Eigen::VectorXd::Zero(a.rows());
        for (std::size_t i = 0; i < s.p.n_flowing; ++i) shift[3 * i + c] = 1;
        EXPECT_LE((l * shift).lpNorm<Eigen::Infinity>(), 1e-13 * amax) << c;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Solver

TEST(LubricationResistanceSolver, SolvedVelocitiesBalanceEveryParticle) {
  auto s = make_system(8, 6, 4);
  s.drag.scaling = DragScaling::source;
  // Bottom row at rest, top row sliding with the flow, as in a shear cell.
  const double top_y = s.p.y[s.p.top_begin()];
  for (std::size_t k = s.p.bottom_begin(); k < s.p.size(); ++k)
    set_vel(s.p, k, {k >= s.p.top_begin() ? s.flow.shear_rate * top_y : 0.0, 0.0}, 0.0);
  for (std::size_t i = 0; i < s.p.n_flowing; ++i) set_vel(s.p, i, V2::Zero(), 0.0);
  const auto fx_before = s.p.fx;
  const auto walls_before = s.p.vx;
  ResistanceSolver solver;
  const auto st = solver.solve(s.p, s.box, s.list, s.flow, s.drag, s.lub);
  EXPECT_TRUE(st.converged);
  EXPECT_GT(st.iterations, 5);
  EXPECT_LE(st.relative_residual, 1e-10);
  EXPECT_TRUE(std::equal(fx_before.begin(), fx_before.end(), s.p.fx.begin()));
  for (std::size_t k = s.p.n_flowing; k < s.p.size(); ++k) EXPECT_EQ(s.p.vx[k], walls_before[k]);
  const Eigen::VectorXd balance = force_balance(s);
  const double scale = solver.rhs().lpNorm<Eigen::Infinity>();
  EXPECT_LE(balance.lpNorm<Eigen::Infinity>(), 1e-8 * scale);
  // The coupling matters: the explicit drag-only velocities are far from balanced.
  auto t = s;
  for (std::size_t i = 0; i < t.p.n_flowing; ++i) {
    const auto v = DiscDrag::make(t.drag, 2 * t.p.radius[i])
                       .solve_velocity(flow_at(t.flow, t.p.x[i], t.p.y[i]),
                                       {{t.p.fx[i], t.p.fy[i]}, t.p.torque[i]});
    set_vel(t.p, i, v.u, v.omega);
  }
  EXPECT_GT(force_balance(t).lpNorm<Eigen::Infinity>(), 1e-2 * scale);
}

TEST(LubricationResistanceSolver, WithoutLubricatedPairsIsTheExplicitDragSolution) {
  // Square lattice, spacing 3: listed pairs (skin 2.5) but every gap beyond reach.
  System s;
  const int nx = 6, ny = 4, n = nx * ny;
  s.box = Box(3.0 * nx);
  s.p.resize(n + 2);
  s.p.n_flowing = n;
  s.p.n_bottom = 1;
  s.p.n_top = 1;
  RandomStream rng(3);
  for (int i = 0; i < n; ++i) {
    set_disc(s.p, i, 3.0 * (i % nx) + 1.0, 3.0 * (i / nx) + 3.0, rng.uniform(0.4, 0.6));
    set_vel(s.p, i, {rng.uniform(-1, 1), rng.uniform(-1, 1)}, rng.uniform(-1, 1));
    s.p.fx[i] = rng.uniform(-2, 2);
    s.p.fy[i] = rng.uniform(-2, 2);
    s.p.torque[i] = rng.uniform(-1, 1);
  }
  set_wall_disc(s.p, n, 1.0, 0.0, 0.5);
  set_wall_disc(s.p, n + 1, 1.0, 3.0 * ny + 3.0, 0.5);
  s.p.vx[n + 1] = 2.0;
  s.list = brute_force_pairs(s.p, s.box, 2.5);
  ASSERT_GT(s.list.pairs(), 20u);
  for (auto scaling : {DragScaling::source, DragScaling::diameter}) {
    s.drag.scaling = scaling;
    auto q = s;
    ResistanceSolver solver;
    const auto st = solver.solve(q.p, q.box, q.list, q.flow, q.drag, q.lub);
    EXPECT_EQ(solver.lubricated_pairs(), 0u);
    EXPECT_TRUE(st.converged);
    EXPECT_EQ(st.iterations, 0);
    for (int i = 0; i < n; ++i) {
      const auto v = DiscDrag::make(s.drag, 2 * s.p.radius[i])
                         .solve_velocity(flow_at(s.flow, s.p.x[i], s.p.y[i]),
                                         {{s.p.fx[i], s.p.fy[i]}, s.p.torque[i]});
      EXPECT_EQ(q.p.vx[i], v.u.x()) << i;
      EXPECT_EQ(q.p.vy[i], v.u.y()) << i;
      EXPECT_EQ(q.p.omega[i], v.omega) << i;
    }
    EXPECT_EQ(q.p.vx[n + 1], 2.0);
  }
}

TEST(LubricationResistanceSolver, WarmStartConvergesFaster) {
  auto s = make_system(8, 6, 9);
  ResistanceSolver solver;
  for (std::size_t i = 0; i < s.p.n_flowing; ++i) set_vel(s.p, i, V2::Zero(), 0.0);
  const auto cold = solver.solve(s.p, s.box, s.list, s.flow, s.drag, s.lub);
  ASSERT_TRUE(cold.converged);
  EXPECT_GT(cold.iterations, 10);
  // From its own solution: nothing (or one polishing step) left to do.
  const auto again = solver.solve(s.p, s.box, s.list, s.flow, s.drag, s.lub);
  EXPECT_LE(again.iterations, 1);
  // A step later: the loads and positions moved slightly.
  RandomStream rng(21);
  for (std::size_t i = 0; i < s.p.n_flowing; ++i) {
    s.p.fx[i] *= 1 + 1e-5 * rng.uniform(-1, 1);
    s.p.x[i] = s.box.wrap(s.p.x[i] + 1e-6 * rng.uniform(-1, 1));
  }
  auto fresh = s;
  for (std::size_t i = 0; i < fresh.p.n_flowing; ++i) set_vel(fresh.p, i, V2::Zero(), 0.0);
  const auto warm = solver.solve(s.p, s.box, s.list, s.flow, s.drag, s.lub);
  ResistanceSolver other;
  const auto cold2 = other.solve(fresh.p, fresh.box, fresh.list, fresh.flow, fresh.drag, fresh.lub);
  ASSERT_TRUE(warm.converged);
  ASSERT_TRUE(cold2.converged);
  EXPECT_LT(warm.iterations, cold2.iterations);
  EXPECT_LE((velocities(s.p) - velocities(fresh.p)).lpNorm<Eigen::Infinity>(), 1e-7);
}

// The in-place refill (same pairs) and the rebuild (a pair leaving the range)
// both give the matrix a fresh solver assembles.
TEST(LubricationResistanceSolver, RefilledMatrixEqualsAFreshAssembly) {
  auto s = make_system(5, 4, 13);
  ResistanceSolver reused;
  reused.assemble(s.p, s.box, s.list, s.flow, s.drag, s.lub);
  auto compare = [&](const char* what) {
    ResistanceSolver fresh;
    fresh.assemble(s.p, s.box, s.list, s.flow, s.drag, s.lub);
    reused.assemble(s.p, s.box, s.list, s.flow, s.drag, s.lub);
    EXPECT_EQ(reused.lubricated_pairs(), fresh.lubricated_pairs()) << what;
    EXPECT_EQ(
        (Eigen::MatrixXd(reused.matrix()) - Eigen::MatrixXd(fresh.matrix())).cwiseAbs().maxCoeff(),
        0.0)
        << what;
    EXPECT_EQ((reused.rhs() - fresh.rhs()).cwiseAbs().maxCoeff(), 0.0) << what;
    return fresh.lubricated_pairs();
  };
  for (std::size_t i = 0; i < s.p.n_flowing; ++i) s.p.y[i] += 1e-3 * std::sin(double(i));
  const std::size_t before = compare("refilled");
  s.p.y[0] -= 2.0;  // pull disc 0 down through the wall row: its pairs change
  const std::size_t after = compare("rebuilt");
  EXPECT_NE(before, after);
}

// ---------------------------------------------------------------------------
// Explicit step limit

// Two equal discs in saturated contact (overlap 0.1, so c_n stays at its
// maximum), approaching and sliding with spins, integrated with kick-drift-kick
// (the force from the half-step velocities, as the replica sequences it) under
// lubrication alone. Returns the relative normal velocity after every step.
std::vector<double> verlet_pair(const LubricationParams& lp, double d, double dt, int steps) {
  auto s = two(d / 2, d / 2, -0.1, 0.4);
  const V2 n(std::cos(0.4), std::sin(0.4)), t(-n.y(), n.x());
  set_vel(s.p, 0, -1e-9 * n + 2e-9 * t, 1e-9);
  set_vel(s.p, 1, 1e-9 * n, -3e-9);
  auto kick = [&](double h) {
    for (std::size_t i = 0; i < 2; ++i) {
      s.p.vx[i] += h * s.p.fx[i] * s.p.inv_mass[i];
      s.p.vy[i] += h * s.p.fy[i] * s.p.inv_mass[i];
      s.p.omega[i] += h * s.p.torque[i] * s.p.inv_inertia[i];
    }
  };
  std::vector<double> un;
  zero_forces(s.p);
  add_lubrication_forces(s.p, s.box, s.list, lp);
  for (int k = 0; k < steps; ++k) {
    kick(0.5 * dt);
    for (std::size_t i = 0; i < 2; ++i) {
      s.p.x[i] = s.box.wrap(s.p.x[i] + dt * s.p.vx[i]);
      s.p.y[i] += dt * s.p.vy[i];
    }
    zero_forces(s.p);
    add_lubrication_forces(s.p, s.box, s.list, lp);
    kick(0.5 * dt);
    un.push_back((vel(s.p, 0) - vel(s.p, 1)).dot(n));
  }
  EXPECT_LT((pos(s.p, 0) - pos(s.p, 1)).norm(), d - 0.05);  // still saturated
  return un;
}

TEST(LubricationStepLimit, IsTheVerletBoundOfTheSaturatedPair) {
  for (auto [lp, d] : std::vector<std::pair<LubricationParams, double>>{
           {LubricationParams{}, 1.0}, {LubricationParams{2.0, 0.03}, 0.8}}) {
    const double m = kPi * d * d / 4, m_ij = m / 2;
    const double cn = 3.0 / 8 * kPi * lp.eta_f * d / lp.regularisation;
    const double limit = lubrication_step_limit(lp, d);
    EXPECT_NEAR(limit, 2 * m_ij / cn, 1e-15 * limit);
    const double u0 = -2e-9;

    for (double f : {0.9, 0.99}) {
      const auto un = verlet_pair(lp, d, f * limit, 400);
      double worst = 0;
      for (double u : un) worst = std::max(worst, std::abs(u));
      EXPECT_LE(worst, std::abs(u0)) << f;
      EXPECT_LT(std::abs(un.back()), 1e-2 * std::abs(u0)) << f;  // decays
    }
    for (double f : {1.01, 1.2}) {
      const int steps = f > 1.1 ? 30 : 400;
      const auto un = verlet_pair(lp, d, f * limit, steps);
      EXPECT_GT(std::abs(un.back()), 50 * std::abs(un.front())) << f;  // grows
      for (std::size_t k = 1; k < un.size(); ++k) EXPECT_LT(un[k] * un[k - 1], 0) << f << " " << k;
    }
  }
}

}  // namespace
}  // namespace rheo2d::test
