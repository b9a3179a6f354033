// The ellipse contact geometry alone (core/contact/ellipse_contact.hpp) on a
// fixed set of 10^4 pairs at alpha = 3 (the flagship aspect ratio), major
// axes flat-polydisperse by +-25 %, random orientations, centres placed so
// that the depth along the centre line is uniform in [-0.01, 0.03] <d>
// (three quarters overlapping, the rest just apart: what a Verlet list hands
// the kernel after its bounding-circle cull):
//   * Cold: no cached lambda (the automatic guess h_i / (h_i + h_j));
//   * Cached: lambda cached from the previous step, emulated as the converged
//     lambda of the same pair before a relative move of 1e-3 <d> and 1e-3 rad
//     (a generous DEM step; smaller steps converge in fewer iterations);
//   * Theta: as Cached but from the angle (one sin/cos pair per ellipse per call
//     included), the other two take the axis as a precomputed unit vector;
//   * Disc: the disc formula of pair_forces.hpp (normal, overlap, midway
//     point) on the same centres with the equal-area radii sqrt(ab), for the
//     cost ratio.
// Each iteration evaluates all 10^4 pairs; `per_pair` is the time per pair.
//
// And the whole pair-force kernel (PairSystem::add_contact_forces, frictional;
// BM_EllipseForceKernel, BM_DiscForceKernel) on the benchmark cells of
// bench_step.cpp (N = 1000, alpha = 3 ellipses and the disc cell; as prepared,
// at a strain of 0.2, and sheared on to 2, where the ellipse cell has three
// times the contacts), without integration or list builds: two position sets
// one time step apart (x + v dt, theta + omega dt) alternate, so every
// evaluation starts from the lambda cache and springs of the previous step,
// as in a run (the list is freshly built, so pairs never solved hold the cold
// guess). `per_particle` is the time per particle and evaluation; counters,
// per particle: the pairs each stage of the ellipse loop sees (list, bounding
// circles overlapping, proved apart at the cached lambda without a Newton
// step, solved, touching), and the Newton steps per solved pair.
// Run:
//   build/release/bench/rheo2d_bench --benchmark_filter='EllipseContact|DiscContactSameCentres|ForceKernel'
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <numbers>
#include <tuple>
#include <vector>

#include "contact/contact_law.hpp"
#include "contact/ellipse_contact.hpp"
#include "pair_system.hpp"
#include "random.hpp"
#include "shear_cell_fixture.hpp"

namespace rheo2d::bench {
namespace {

constexpr std::size_t kPairs = 10000;

struct PairSet {
  std::vector<Ellipse> i, j;
  std::vector<OrientedEllipse> oi, oj;
  std::vector<double> cached;  // lambda of the previous step
  double cold_iterations = 0, cached_iterations = 0;
};

const PairSet& pair_set() {
  static const PairSet set = [] {
    PairSet s;
    RandomStream rng(20240611);
    const double alpha = 3.0, pi = std::numbers::pi;
    // a0: the semi-major axis of an ellipse whose equal-area diameter is 1
    const double a0 = 0.5 * std::sqrt(alpha);
    auto ellipse = [&] {
      const double a = a0 * rng.uniform(0.75, 1.25);
      return Ellipse{Eigen::Vector2d::Zero(), a, a / alpha, rng.uniform(0, 2 * pi)};
    };
    long cold = 0, cached = 0;
    for (std::size_t k = 0; k < kPairs; ++k) {
      Ellipse ei = ellipse(), ej = ellipse();
      ei.centre = Eigen::Vector2d(rng.uniform(0, 10), rng.uniform(0, 10));
      const double phi = rng.uniform(0, 2 * pi);
      const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
      ej.centre = ei.centre + u;
      const double tangent = 1.0 / ellipse_contact(ei, ej).scale;  // s is proportional to |r|
      ej.centre = ei.centre + (tangent - rng.uniform(-0.01, 0.03)) * u;
      // the previous step: j moved by 1e-3 <d> and turned by 1e-3 rad relative to i
      const double psi = rng.uniform(0, 2 * pi);
      const Ellipse before{ej.centre - 1e-3 * Eigen::Vector2d(std::cos(psi), std::sin(psi)), ej.a,
                           ej.b, ej.theta - 1e-3};
      s.cached.push_back(ellipse_contact(ei, before).lambda);
      s.i.push_back(ei);
      s.j.push_back(ej);
      s.oi.push_back(OrientedEllipse::from(ei));
      s.oj.push_back(OrientedEllipse::from(ej));
      cold += ellipse_contact(ei, ej).iterations;
      cached += ellipse_contact(ei, ej, s.cached.back()).iterations;
    }
    s.cold_iterations = double(cold) / kPairs;
    s.cached_iterations = double(cached) / kPairs;
    return s;
  }();
  return set;
}

void per_pair_counters(benchmark::State& state, double iterations) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPairs));
  state.counters["per_pair"] = benchmark::Counter(
      double(kPairs), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  if (iterations > 0) state.counters["newton_iterations"] = iterations;
}

void BM_EllipseContactCold(benchmark::State& state) {
  const PairSet& s = pair_set();
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t k = 0; k < kPairs; ++k) {
      const EllipseContact c = ellipse_contact(s.oi[k], s.oj[k]);
      sum += c.overlap + c.point.x() + c.normal.y();
    }
    benchmark::DoNotOptimize(sum);
  }
  per_pair_counters(state, s.cold_iterations);
}
BENCHMARK(BM_EllipseContactCold)->Unit(benchmark::kMicrosecond);

void BM_EllipseContactCached(benchmark::State& state) {
  const PairSet& s = pair_set();
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t k = 0; k < kPairs; ++k) {
      const EllipseContact c = ellipse_contact(s.oi[k], s.oj[k], s.cached[k]);
      sum += c.overlap + c.point.x() + c.normal.y();
    }
    benchmark::DoNotOptimize(sum);
  }
  per_pair_counters(state, s.cached_iterations);
}
BENCHMARK(BM_EllipseContactCached)->Unit(benchmark::kMicrosecond);

void BM_EllipseContactThetaCached(benchmark::State& state) {
  const PairSet& s = pair_set();
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t k = 0; k < kPairs; ++k) {
      const EllipseContact c = ellipse_contact(s.i[k], s.j[k], s.cached[k]);
      sum += c.overlap + c.point.x() + c.normal.y();
    }
    benchmark::DoNotOptimize(sum);
  }
  per_pair_counters(state, s.cached_iterations);
}
BENCHMARK(BM_EllipseContactThetaCached)->Unit(benchmark::kMicrosecond);

// pair_forces.hpp's geometry for every pair (the sqrt taken for all, touching
// or not, as the ellipse kernel does its work for all).
void BM_DiscContactSameCentres(benchmark::State& state) {
  const PairSet& s = pair_set();
  std::vector<double> x, y, rad;
  for (std::size_t k = 0; k < kPairs; ++k) {
    x.push_back(s.i[k].centre.x());
    y.push_back(s.i[k].centre.y());
    rad.push_back(std::sqrt(s.i[k].a * s.i[k].b));
    x.push_back(s.j[k].centre.x());
    y.push_back(s.j[k].centre.y());
    rad.push_back(std::sqrt(s.j[k].a * s.j[k].b));
  }
  for (auto _ : state) {
    double sum = 0;
    for (std::size_t k = 0; k < 2 * kPairs; k += 2) {
      const double dx = x[k] - x[k + 1], dy = y[k] - y[k + 1];
      const double r = std::sqrt(dx * dx + dy * dy), inv_r = 1.0 / r;
      const double nx = dx * inv_r, ny = dy * inv_r;
      const double overlap = rad[k] + rad[k + 1] - r;
      const double px = x[k] - (rad[k] - 0.5 * overlap) * nx;
      sum += overlap + px + ny;
    }
    benchmark::DoNotOptimize(sum);
  }
  per_pair_counters(state, 0);
}
BENCHMARK(BM_DiscContactSameCentres)->Unit(benchmark::kMicrosecond);

// The pairs each stage of the ellipse loop sees, with the positions and the
// lambda cache the kernel bench below uses (from the other position set).
struct StageCounts {
  double list = 0, bounding = 0, apart_at_cache = 0, solved = 0, touching = 0, iterations = 0;
};

StageCounts stage_counts(const PairSystem& sys) {
  StageCounts c;
  const auto& p = sys.p;
  const PairList& list = sys.list.pairs();
  long it = 0;
  for (std::size_t i = 0; i + 1 < list.offset.size(); ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.neighbor[k];
      ++c.list;
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      sys.box.minimum_image(dx, dy);
      const double r2 = dx * dx + dy * dy, rsum = p.radius[i] + p.radius[j];
      if (r2 >= rsum * rsum) continue;
      ++c.bounding;
      const PwMaximum m = pw_maximum(ellipse_shape(p.radius[i], p.minor[i], p.theta[i]),
                                     ellipse_shape(p.radius[j], p.minor[j], p.theta[j]), -dx, -dy, r2,
                                     sys.lambda[k], kForceNewtonTolerance);
      if (m.apart && m.iterations == 0) {
        ++c.apart_at_cache;
        continue;
      }
      ++c.solved;
      it += m.iterations;
      c.touching += !m.apart;
    }
  c.iterations = c.solved > 0 ? double(it) / c.solved : 0.0;
  return c;
}

// The benchmark cell sheared on to `strain` (its own replica: bench_step.cpp's
// prepared cell stays as it is). At strain 0.2 (the prepared cell) the
// ellipse cell is still dilated from the shear start, with half the contacts
// it has later (~0.5 touching pairs per particle, ~1.1 after a strain of 2).
Replica& sheared_cell(int n, CellKind kind, double strain) {
  if (strain <= 0.2) return prepared_cell(n, 0.4, kind);
  static std::map<std::tuple<int, CellKind, double>, std::unique_ptr<Replica>> cache;
  auto& slot = cache[{n, kind, strain}];
  if (!slot) {
    slot = std::make_unique<Replica>(kind == CellKind::ellipses ? dense_ellipse_scene(n, 0.4) : dense_shear_scene(n, 0.4), 42);
    slot->prepare();
    slot->shear_to(strain);
  }
  return *slot;
}

void BM_ForceKernel(benchmark::State& state, CellKind kind) {
  const int n = static_cast<int>(state.range(0));
  Replica& r = sheared_cell(n, kind, state.range(1) / 10.0);
  PairSystem sys = system_from(r);
  const double dt = r.time_step();
  const FrictionalDiscs law = std::get<FrictionalDiscs>(select_contact_law(r.scene().contact, 1.0));
  const StepContext step{dt};
  // The second position set, one step on.
  aligned_vector<double> x = sys.p.x, y = sys.p.y, theta = sys.p.theta;
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = sys.box.wrap(x[i] + sys.p.vx[i] * dt);
    y[i] += sys.p.vy[i] * dt;
    theta[i] += sys.p.omega[i] * dt;
  }
  auto swap_positions = [&] {
    std::swap(sys.p.x, x);
    std::swap(sys.p.y, y);
    std::swap(sys.p.theta, theta);
  };
  sys.zero_forces();
  sys.add_contact_forces(law, step);  // the cache at the first set
  swap_positions();
  StageCounts c;
  if (sys.p.ellipses) c = stage_counts(sys);
  for (auto _ : state) {
    sys.zero_forces();
    sys.add_contact_forces(law, step);
    benchmark::ClobberMemory();
    swap_positions();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["per_particle"] = benchmark::Counter(
      double(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["pairs_in_list"] = static_cast<double>(sys.list.pairs().pairs()) / n;
  if (sys.p.ellipses) {
    state.counters["bounding"] = c.bounding / n;
    state.counters["apart_at_cache"] = c.apart_at_cache / n;
    state.counters["solved"] = c.solved / n;
    state.counters["touching"] = c.touching / n;
    state.counters["newton_iterations"] = c.iterations;
  }
}
void BM_EllipseForceKernel(benchmark::State& state) { BM_ForceKernel(state, CellKind::ellipses); }
void BM_DiscForceKernel(benchmark::State& state) { BM_ForceKernel(state, CellKind::granular); }
BENCHMARK(BM_EllipseForceKernel)->ArgsProduct({{1000}, {2, 20}})->ArgNames({"N", "strain_x10"})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DiscForceKernel)->ArgsProduct({{1000}, {2, 20}})->ArgNames({"N", "strain_x10"})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rheo2d::bench
