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
// Run:
//   build/release/bench/rheo2d_bench --benchmark_filter='EllipseContact|DiscContactSameCentres'
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "contact/ellipse_contact.hpp"
#include "random.hpp"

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

}  // namespace
}  // namespace rheo2d::bench
