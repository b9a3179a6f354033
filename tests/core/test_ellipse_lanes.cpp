// The ellipse pair loop solves its candidate contacts two at a time in SSE2
// lanes and falls back to the scalar solve per lane; a system of two
// ellipses has one candidate and only ever takes the scalar path. Here 200
// touching frictional pairs (alpha 1-10, depths 1e-5 to 5e-2, random
// velocities and spins) sit far apart in one box, so most are solved in
// lanes, and each pair's forces and torques must equal those of the same
// pair alone (scalar path). Alone, the pair is tried in both orders: the
// list may store it either way round, which picks another point within the
// solver's tolerance (~1e-12 relative). The same pair twice in one system
// (both lanes the same pair, the copy shifted in x) must give the lone
// pair's numbers to round-off.
#include <algorithm>
#include <cmath>
#include <vector>

#include "contact/ellipse_contact.hpp"
#include "test_helpers.hpp"

namespace rheo2d::test {
namespace {

struct PairSpec {
  double xi, yi, ai, bi, ti, xj, yj, aj, bj, tj, v[6];
};

PairSystem ellipse_system(std::size_t n) {
  PairSystem s;
  s.reorder_every = 0;
  s.p.resize(n);
  s.p.n_flowing = n;
  s.p.ellipses = true;
  s.box = Box(4000.0);
  return s;
}

// Places pair `q` at slots (2c, 2c + 1) shifted by dx, in the given order.
void place(PairSystem& s, std::size_t c, const PairSpec& q, double dx, bool swap, std::uint32_t id0) {
  const std::size_t a = 2 * c + (swap ? 1 : 0), b = 2 * c + (swap ? 0 : 1);
  set_ellipse(s.p, a, q.xi + dx, q.yi, q.ai, q.bi, q.ti);
  set_ellipse(s.p, b, q.xj + dx, q.yj, q.aj, q.bj, q.tj);
  s.p.id[a] = id0;
  s.p.id[b] = id0 + 1;
  s.p.vx[a] = q.v[0], s.p.vy[a] = q.v[1], s.p.omega[a] = q.v[2];
  s.p.vx[b] = q.v[3], s.p.vy[b] = q.v[4], s.p.omega[b] = q.v[5];
}

// |difference| of i's force and both torques, relative to |F_i|.
double difference(const PairSystem& s, std::uint32_t id_s, const PairSystem& t, std::uint32_t id_t) {
  const std::size_t si = index_of_id(s.p, id_s), sj = index_of_id(s.p, id_s + 1);
  const std::size_t ti = index_of_id(t.p, id_t), tj = index_of_id(t.p, id_t + 1);
  const double f = std::hypot(t.p.fx[ti], t.p.fy[ti]);
  return (std::abs(s.p.fx[si] - t.p.fx[ti]) + std::abs(s.p.fy[si] - t.p.fy[ti]) +
          std::abs(s.p.torque[si] - t.p.torque[ti]) + std::abs(s.p.torque[sj] - t.p.torque[tj])) / f;
}

TEST(EllipseLanes, PairsSolvedTwoAtATimeEqualEachPairAlone) {
  ContactSpec spec;
  spec.restitution = 0.5;
  spec.friction = 0.4;
  spec.clamp_normal = false;  // (clamped, a shallow pair separating fast has no force at all to compare)
  const auto law = make_law<FrictionalDiscs>(spec);
  const StepContext ctx{1e-4};
  RandomStream rng(7);
  const int pairs = 200;
  std::vector<PairSpec> spec_of(pairs);
  PairSystem all = ellipse_system(2 * pairs);
  for (int m = 0; m < pairs; ++m) {
    PairSpec& q = spec_of[m];
    const double alpha = rng.uniform(1.0, 10.0), d1 = rng.uniform(0.6, 1.4), d2 = rng.uniform(0.6, 1.4);
    q.ai = 0.5 * d1 * std::sqrt(alpha), q.bi = 0.5 * d1 / std::sqrt(alpha), q.ti = rng.uniform(0, 2 * kPi);
    q.aj = 0.5 * d2 * std::sqrt(alpha), q.bj = 0.5 * d2 / std::sqrt(alpha), q.tj = rng.uniform(0, 2 * kPi);
    q.xi = 50 + 20 * (m % 150), q.yi = 50 + 20 * (m / 150);
    const double angle = rng.uniform(0, 2 * kPi), ux = std::cos(angle), uy = std::sin(angle);
    // Along the direction u the pair touches at 1 / s of unit separation;
    // pressed in by a depth log-uniform in [1e-5, 5e-2].
    const Ellipse ei{{q.xi, q.yi}, q.ai, q.bi, q.ti}, ej{{q.xi + ux, q.yi + uy}, q.aj, q.bj, q.tj};
    const double tangent = 1.0 / ellipse_contact(ei, ej).scale, depth = std::pow(10.0, rng.uniform(-5, -1.3));
    q.xj = q.xi + (tangent - depth) * ux, q.yj = q.yi + (tangent - depth) * uy;
    for (double& v : q.v) v = rng.uniform(-1, 1);
    place(all, m, q, 0.0, false, 2 * m);
  }
  start(all, law, ctx);
  double worst = 0, worst_twice = 0;
  for (int m = 0; m < pairs; ++m) {
    double alone = 1e300;
    for (const bool swap : {false, true}) {
      PairSystem one = ellipse_system(2);
      place(one, 0, spec_of[m], 0.0, swap, 0);
      start(one, law, ctx);
      ASSERT_GT(std::hypot(one.p.fx[index_of_id(one.p, 0)], one.p.fy[index_of_id(one.p, 0)]), 0.0)
          << "pair " << m << " swap " << swap << " list " << one.list.pairs().pairs();
      alone = std::min(alone, difference(all, 2 * m, one, 0));
      if (!swap) {
        PairSystem twice = ellipse_system(4);
        place(twice, 0, spec_of[m], 0.0, false, 0);
        place(twice, 1, spec_of[m], 100.0, false, 2);
        start(twice, law, ctx);
        // The copy at x + 100 differs from the pair by the rounding of its
        // coordinates; the one at x must give the lone pair's numbers.
        worst_twice = std::max(worst_twice, difference(twice, 0, one, 0));
      }
    }
    worst = std::max(worst, alone);
  }
  std::printf("200 pairs: worst relative difference from the lone pair %.2e (in one system), %.2e (twice)\n", worst,
              worst_twice);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_twice, 1e-13);
}

}  // namespace
}  // namespace rheo2d::test
