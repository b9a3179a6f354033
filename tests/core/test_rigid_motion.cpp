// Contact kinematics under motions that must not load the tangential spring.
// The spring integrates the slip u_t at the contact point; a motion with no
// slip (a rigid rotation of a touching pair, a disc rolling on a wall) must
// leave it, and the forces in the pair's own frame, unchanged, however long it
// lasts. The motions are prescribed by the test (positions, velocities and
// spins set each step from the exact rigid-body motion; no kick or drift), so
// whatever the spring does comes from the contact law alone.
#include <cmath>
#include <cstdio>
#include <vector>

#include "test_helpers.hpp"
#include "walls/shear_walls.hpp"

namespace rheo2d::test {
namespace {

// The force on i of the single recorded contact, split along the pair's n
// (from j to i) and t = z x n, and the contact's spring.
struct PairForce {
  double fn, ft, spring;
};
PairForce evaluate(PairSystem& s, const FrictionalDiscs& law, const StepContext& ctx) {
  std::vector<ContactRecord> rec;
  s.zero_forces();
  s.add_contact_forces(law, ctx, ContactRecorder{&rec});
  EXPECT_EQ(rec.size(), 1u) << "the pair must stay in contact";
  if (rec.size() != 1) return {0, 0, 0};
  const ContactRecord& c = rec[0];
  const double d = std::hypot(c.rx, c.ry), nx = c.rx / d, ny = c.ry / d;
  // The list keeps exactly one slot for the pair (asserted by the callers).
  return {c.fx * nx + c.fy * ny, -c.fx * ny + c.fy * nx, s.history.spring[0]};
}

// Frame objectivity. Discs A (r = 0.5) and B (r = 0.4), flowing, touching
// with overlap 0.01. First the tangential spring is loaded to half the Coulomb
// cap (the test holds the discs and slides B's contact point over A at a
// constant slip), then the pair moves as one rigid body: its centre of mass
// translates at V (across the periodic boundary) and the pair rotates about it
// at Omega, each disc spinning at Omega:
//   x_k(t) = C + V t + R(Omega t)(x_k(0) - C),  v_k = V + Omega z x (x_k - C - V t),  w_k = Omega.
// The relative velocity at the contact point is then
//   Omega z x r_ij - Omega (a_i + a_j) t = Omega (|r_ij| - a_i - a_j) t = 0
// (a_i + a_j = r_i + r_j - delta = |r_ij|), so the spring must keep its value
// and f_n = k_n delta, f_t = -k_t s keep theirs in the rotating frame, over
// 2.2 turns (8000 steps, with list rebuilds as the discs move by more than the
// skin). Both senses of rotation, both signs of the stored spring, e = 1 and
// e = 0.5 (the dashpots see u = 0).
// Tolerances: the positions are rotated from the start each step (~1e-15
// absolute), so the overlap carries ~1e-13 relative round-off: f_n to 1e-11
// f_n; the spring may drift by the round-off slip (~1e-15) times dt per step,
// ~1e-14 over the run: k_t s to 1e-11 f_n. A spurious slip of even 1e-6 Omega
// delta (lever arms off by 1e-8) would move k_t s by ~1e-5 f_n over the run.
TEST(FrameObjectivity, RigidlyCorotatingPairKeepsItsNormalAndTangentialForces) {
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.kt_over_kn = 0.5;
  spec.friction = 0.4;
  const double kn = spec.kn_over_P, kt = spec.kt_over_kn * kn, mu = spec.friction;
  const double ra = 0.5, rb = 0.4, delta = 1e-2, lx = 12.0;
  const double ma = kPi * ra * ra, mb = kPi * rb * rb;
  const double dt = collision_time(ma * mb / (ma + mb), kn) / 50.0;
  const int steps = 8000;
  for (double e : {1.0, 0.5}) {
    for (double omega : {5.0, -5.0}) {
      for (double load_sign : {1.0, -1.0}) {
        SCOPED_TRACE(::testing::Message() << "e = " << e << ", Omega = " << omega << ", spring sign " << load_sign);
        spec.restitution = e;
        const auto law = make_law<FrictionalDiscs>(spec);
        const StepContext ctx{dt};
        PairSystem s;
        s.reorder_every = 0;
        s.box = Box(lx);
        s.p.resize(2);
        s.p.n_flowing = 2;
        const double phi0 = 0.7, dist = ra + rb - delta;
        const double x0[2] = {lx - 1.0, lx - 1.0 + dist * std::cos(phi0)};
        const double y0[2] = {3.0, 3.0 + dist * std::sin(phi0)};
        set_disc(s.p, 0, x0[0], y0[0], ra);
        set_disc(s.p, 1, s.box.wrap(x0[1]), y0[1], rb);
        s.rebuild(0.0, 0.0, true);
        ASSERT_EQ(s.list.pairs().neighbor.size(), 1u);

        // Loading: B's contact point slides over A (spin of B only) until
        // k_t |s| = mu f_n / 2, below the cap: a sticking, loaded contact.
        const double fn = kn * delta, target = 0.5 * mu * fn / kt;
        const double a1 = rb - 0.5 * delta;
        s.p.omega[1] = load_sign * 0.3 / a1;  // |u_t| = 0.3
        PairForce f{};
        for (int k = 0; k < 100000; ++k) {
          f = evaluate(s, law, ctx);
          if (std::abs(f.spring) >= target) break;
        }
        ASSERT_GE(std::abs(f.spring), target);
        ASSERT_LT(kt * std::abs(f.spring), 0.9 * mu * f.fn) << "the loaded spring should stick";
        // The rotation must keep f_t = -k_t s0 (u_t = 0: no dashpot share).
        const double s0 = f.spring, ft0 = -kt * s0;

        // Rigid motion about the centre of mass.
        const double M = ma + mb;
        const double cx = (ma * x0[0] + mb * x0[1]) / M, cy = (ma * y0[0] + mb * y0[1]) / M;
        const double Vx = 0.8, Vy = -0.1;
        double worst_fn = 0, worst_ft = 0, worst_spring = 0;
        int rebuilds = 0;
        for (int n = 1; n <= steps; ++n) {
          const double t = n * dt, c = std::cos(omega * t), sn = std::sin(omega * t);
          for (int k = 0; k < 2; ++k) {
            const double dx = x0[k] - cx, dy = y0[k] - cy;
            const double rx = c * dx - sn * dy, ry = sn * dx + c * dy;  // R(Omega t) (x_k(0) - C)
            const std::size_t i = index_of_id(s.p, static_cast<std::uint32_t>(k));
            const double x = cx + Vx * t + rx;
            s.p.x[i] = x - lx * std::floor(x / lx);
            s.p.y[i] = cy + Vy * t + ry;
            s.p.vx[i] = Vx - omega * ry;
            s.p.vy[i] = Vy + omega * rx;
            s.p.omega[i] = omega;
          }
          rebuilds += s.rebuild_if_needed(0.0, 0.0, true);
          ASSERT_EQ(s.list.pairs().neighbor.size(), 1u);
          const PairForce g = evaluate(s, law, ctx);
          // The spring is a scalar along t, the same from either side of the pair.
          worst_fn = std::max(worst_fn, std::abs(g.fn - fn));
          worst_ft = std::max(worst_ft, std::abs(g.ft - ft0));
          worst_spring = std::max(worst_spring, std::abs(kt * (g.spring - s0)));
          ASSERT_NEAR(g.fn, fn, 1e-11 * fn) << "step " << n;
          ASSERT_NEAR(kt * g.spring, kt * s0, 1e-11 * fn) << "step " << n;
          // f_t = F . t in the pair's frame (the same whichever particle the
          // list holds first: F, n and t all flip).
          ASSERT_NEAR(g.ft, ft0, 1e-11 * fn) << "step " << n;
        }
        EXPECT_GT(rebuilds, 2) << "the motion should outrun the skin";
        std::printf("e %.1f Omega %+.0f: k_t s0 = %+.4f mu f_n; over %d steps max |df_n| %.2e, |df_t| %.2e, "
                    "k_t |ds| %.2e (f_n = %.0f), %d rebuilds\n",
                    e, omega, kt * s0 / (mu * fn), steps, worst_fn, worst_ft, worst_spring, fn, rebuilds);
      }
    }
  }
}

// Rolling without slip on a wall particle. Disc B (r_B, flowing) rolls on a
// wall disc A (r_A) of a shear wall row, A translating with the row at U
// (placed by ShearWalls each step), B's centre on a circle of radius
// R = r_A + r_B - delta about A's centre at angular rate Omega_c:
//   x_B = x_A + R n(phi),  phi = phi_0 + Omega_c t,  v_B = U + Omega_c R t,
// and B spinning so that its contact point (midway through the overlap, at
// a_B = r_B - delta/2 from its centre) moves with A's surface point there:
//   u_t = Omega_c R - a_B w_B - a_A w_A = 0  =>  w_B = Omega_c R / a_B  (walls do not rotate: w_A = 0).
// The spring must stay zero (to round-off) and the force normal: f_t = 0,
// f_n = k_n delta, over an arc of 1.2 rad in either direction, on a fixed
// bottom row (U = 0, B on top of A) and on a moving top row (U = 1.5, B under
// A), for e = 1 and e = 0.5. A positive control with B not spinning (a slip
// Omega_c R) shows that the same measurement sees a slip.
// Tolerances: round-off slip ~1e-15 (velocities ~1): |f_t| and k_t |s| below
// 1e-10 f_n; a lever arm wrong by delta/2 (r_B instead of a_B) gives a slip
// Omega_c R delta / (2 a_B) ~ 1e-2, k_t |s| ~ 3e-4 f_n after one step and the
// cap within the arc.
TEST(Rolling, DiscRollingOnAWallParticleLoadsNoSpring) {
  ContactSpec spec;
  spec.kn_over_P = 1e4;
  spec.kt_over_kn = 0.5;
  spec.friction = 0.4;
  const double kn = spec.kn_over_P, kt = spec.kt_over_kn * kn, mu = spec.friction;
  const double ra = 0.6, rb = 0.45, delta = 1e-2, lx = 10.0, R = ra + rb - delta;
  const double mb = kPi * rb * rb;
  const double dt = collision_time(mb, kn) / 50.0;  // the wall is infinitely heavy: m_ij = m_B
  const double omega_c_size = 1.0, arc = 1.2;
  const int steps = static_cast<int>(arc / (omega_c_size * dt));
  for (double e : {1.0, 0.5}) {
    for (bool top : {false, true}) {
      for (double omega_c : {omega_c_size, -omega_c_size}) {
        for (bool rolling : {true, false}) {
          SCOPED_TRACE(::testing::Message() << "e = " << e << (top ? ", under the moving top row" : ", on the bottom row")
                                            << ", Omega_c = " << omega_c << (rolling ? "" : ", not spinning"));
          spec.restitution = e;
          const auto law = make_law<FrictionalDiscs>(spec);
          const StepContext ctx{dt};
          const double U = top ? 1.5 : 0.0;
          PairSystem s;
          s.reorder_every = 0;
          s.box = Box(lx);
          s.p.resize(3);
          s.p.n_flowing = 1;
          s.p.n_bottom = 1;
          s.p.n_top = 1;
          ShearWalls walls;
          walls.y_bottom = 0.0;
          walls.y_top = 6.0;
          walls.x0_bottom = {2.0};
          walls.x0_top = {7.0};
          set_disc(s.p, 0, 0.0, 0.0, rb);  // B, placed below
          set_wall_disc(s.p, 1, walls.x0_bottom[0], walls.y_bottom, ra);
          set_wall_disc(s.p, 2, walls.x0_top[0], walls.y_top, ra);
          const std::size_t a = top ? 2 : 1;
          // B on top of the bottom disc (n around +y) or under the top one (n around -y).
          const double phi0 = (top ? -0.5 * kPi : 0.5 * kPi) - 0.5 * arc * (omega_c > 0 ? 1 : -1);
          const double aB = rb - 0.5 * delta;
          auto place = [&](double t) {
            walls.x_shift = U * t;
            walls.place(s.p, s.box, U);
            const double phi = phi0 + omega_c * t, nx = std::cos(phi), ny = std::sin(phi);
            s.p.x[0] = s.box.wrap(s.p.x[a] + R * nx);
            s.p.y[0] = s.p.y[a] + R * ny;
            s.p.vx[0] = U + omega_c * R * (-ny);
            s.p.vy[0] = omega_c * R * nx;
            s.p.omega[0] = rolling ? omega_c * R / aB : 0.0;
          };
          place(0.0);
          s.rebuild(0.0, 0.0, true);
          ASSERT_EQ(s.list.pairs().neighbor.size(), 1u);
          const double fn = kn * delta;
          double worst_ft = 0, worst_spring = 0;
          bool slid = false;
          for (int n = 0; n <= steps; ++n) {
            place(n * dt);
            s.rebuild_if_needed(0.0, 0.0, true);
            ASSERT_EQ(s.list.pairs().neighbor.size(), 1u);
            const PairForce f = evaluate(s, law, ctx);
            ASSERT_NEAR(f.fn, fn, 1e-11 * fn) << "step " << n;
            worst_ft = std::max(worst_ft, std::abs(f.ft));
            worst_spring = std::max(worst_spring, kt * std::abs(f.spring));
            slid = slid || std::abs(f.ft) >= mu * f.fn * (1 - 1e-12);
            if (rolling) {
              ASSERT_LE(std::abs(f.ft), 1e-10 * fn) << "step " << n;
              ASSERT_LE(kt * std::abs(f.spring), 1e-10 * fn) << "step " << n;
              // the torque on B: (c - x_B) x F with F normal: zero
              ASSERT_LE(std::abs(s.p.torque[0]), 1e-10 * fn) << "step " << n;
            }
          }
          if (!rolling) {
            // Without spin the contact point slips at Omega_c R: the spring
            // reaches the cap within mu f_n / (k_t Omega_c R dt) ~ 30 steps.
            EXPECT_TRUE(slid) << "the control must slide";
            EXPECT_NEAR(worst_ft, mu * fn, 1e-9 * fn);
          }
          std::printf("e %.1f %s Omega_c %+.0f %s: over %d steps max |f_t| %.2e f_n, k_t |s| %.2e f_n\n", e,
                      top ? "top(U=1.5)" : "bottom    ", omega_c, rolling ? "rolling " : "sliding ", steps,
                      worst_ft / fn, worst_spring / fn);
        }
      }
    }
  }
}

}  // namespace
}  // namespace rheo2d::test
