// The facade: a replica prepares (replica/preparation.cpp), steps
// (replica/stepping.cpp) and is sampled here; replica/impl.hpp holds its
// state and phases.
#include "replica.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <variant>

#include "forces/gravity.hpp"
#include "replica/impl.hpp"

namespace rheo2d {

Sample Replica::Impl::measure(const Snapshot& snap) const {
  Sample s = measure_sample(snap, lees_edwards ? 0.0 : scene.sampling.wall_margin, scene.sampling.bin_width);
  s.time = clock.time;
  s.strain = clock.strain;
  s.shear_strain = clock.shear_strain;
  s.shear_rate = clock.shear_rate;
  s.viscous_number = with_fluid && s.pressure > 0 ? fluid.eta_f * std::abs(clock.shear_rate) / s.pressure : 0.0;
  s.step = clock.step;
  if (scene.restoring.kind != RestoringKind::none) {
    s.restoring_force_big = restoring_now.big;
    s.restoring_force_small = restoring_now.small;
    // F*_b = F_b / (m_b |g|), m_b a big disc's mass as drawn (rho = 1: its
    // area; the draw rescales the nominal diameters so their mean is <d>);
    // linear gravity: |g| at the bottom wall, F-dagger. NaN before the shear
    // (no big mass yet) and without gravity.
    if (scene.gravity.kind != GravityKind::none)
      s.restoring_force_big_reduced =
          restoring_now.big / (restoring.big_mass() * gravity_magnitude(scene.gravity, walls.pressure));
  }
  return s;
}

Replica::Replica(const Scene& scene, std::uint64_t seed) : impl_(std::make_unique<Impl>(scene, seed)) {}
Replica::~Replica() = default;
Replica::Replica(Replica&&) noexcept = default;
Replica& Replica::operator=(Replica&&) noexcept = default;

void Replica::prepare() { impl_->prepare(); }

void Replica::start_from(const ParticleState& s) {
  auto& m = *impl_;
  auto& p = m.sys.p;
  auto refuse = [](const std::string& why) { throw std::invalid_argument("Replica::start_from: " + why); };
  // Everything is checked before anything is changed: a refused state
  // leaves the replica as it was.
  if (m.phase != Phase::built) refuse("the replica has been prepared or started already; start_from needs a new one");
  const std::size_t n = p.size();
  if (s.id.size() != n)
    refuse("the state has " + std::to_string(s.id.size()) + " particles, the scene " + std::to_string(n));
  for (const auto* column : {&s.x, &s.y, &s.vx, &s.vy, &s.radius, &s.theta, &s.omega})
    if (column->size() != n) refuse("the state's columns do not all have one entry per particle");
  if (s.lees_edwards != m.lees_edwards) refuse("the state's boundary is not the scene's");
  if (m.lees_edwards && std::abs(s.y_top - s.y_bottom - m.sys.box.ly) > 1e-9 * m.sys.box.ly)
    refuse("the state's Lees-Edwards box height is not the scene's");
  std::vector<std::size_t> slot(n);
  for (std::size_t i = 0; i < n; ++i) slot[p.id[i]] = i;
  std::vector<char> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (s.id[k] >= n || seen[s.id[k]]) refuse("particle id " + std::to_string(s.id[k]) + " is not in the scene or repeated");
    seen[s.id[k]] = 1;
    const std::size_t i = slot[s.id[k]];
    const double r_full = i < p.n_flowing && !m.swelling.full_radius.empty() ? m.swelling.full_radius[p.id[i]] : p.radius[i];
    if (std::abs(s.radius[k] - r_full) > 1e-12 * r_full)
      refuse("particle " + std::to_string(s.id[k]) + " has radius " + std::to_string(s.radius[k]) +
             ", the scene's is " + std::to_string(r_full));
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = slot[s.id[k]];
    if (i == p.top_begin() && p.n_top > 0) {
      // The top row moves as one body: its shift and vertical velocity are
      // those of its first particle (ShearWalls::place puts it at x0 + shift).
      m.walls.x_shift = s.x[k] - m.walls.x0_top[0];
      m.walls.vy_top = s.vy[k];
    }
    if (i >= p.n_flowing) continue;  // wall rows: placed by the walls
    p.x[i] = s.x[k];
    p.y[i] = s.y[k];
    p.vx[i] = s.vx[k];
    p.vy[i] = s.vy[k];
    p.theta[i] = s.theta[k];
    p.omega[i] = s.omega[k];
  }
  // Full size (a state is never mid-swelling), the walls where the state has them.
  if (!m.swelling.full_radius.empty())
    for (std::size_t i = 0; i < p.n_flowing; ++i) {
      p.radius[i] = m.swelling.full_radius[p.id[i]];
      p.minor[i] = m.swelling.full_minor[p.id[i]];
    }
  m.swelling.now = m.swelling.built = 1.0;
  m.walls.y_top = s.y_top;
  m.sys.box.offset = s.lees_edwards ? s.lees_edwards_offset : 0.0;
  m.sys.history = {};
  m.closing_kick_pending = false;
  m.enter(Phase::shearing);
}

void Replica::shear_to(double target, const std::function<void(const Sample&)>& on_sample) {
  auto& m = *impl_;
  if (m.phase != Phase::shearing) m.prepare();
  // Steady-state averaging starts at the first sample past start_strain
  // and, with start_local_strain > 0, at which also the local strain at the
  // slowest-sheared bulk height has reached start_local_strain.
  const SamplingSpec& spec = m.scene.sampling;
  auto take_sample = [&] {
    const Sample s = m.measure(m.snapshot());
    if (m.tracks_local_strain) m.local_strain.add(m.snapshot(), m.clock.time - m.last_sample_time);
    m.last_sample_time = m.clock.time;
    const double slowest = m.tracks_local_strain ? m.local_strain.slowest_bulk(m.walls, spec.wall_margin)
                                                 : std::numeric_limits<double>::quiet_NaN();
    if (m.block_samples > 0 && std::isnan(m.sampling_start)) {
      // The window is chosen after the run: every sample goes into a block.
      if (m.profile_blocks.empty() || m.profile_blocks.back().sums.samples() == m.block_samples)
        m.profile_blocks.push_back({m.clock.strain, slowest, ProfileAccumulator(m.profiles.bins())});
      m.profile_blocks.back().sums.add(m.snapshot());
    } else {
      if (std::isnan(m.sampling_start) && m.clock.strain >= spec.start_strain - 1e-12 &&
          (spec.start_local_strain <= 0 || slowest >= spec.start_local_strain)) {
        m.sampling_start = m.clock.strain;
        m.sampling_start_local_strain = slowest;
      }
      if (!std::isnan(m.sampling_start)) m.profiles.add(m.snapshot());
    }
    if (on_sample) on_sample(s);
  };
  if (m.drive.kind == DriveKind::steady) {
    const double per_step = m.clock.shear_rate * m.dt;
    const std::int64_t per_sample =
        std::max<std::int64_t>(1, std::llround(m.scene.sampling.every_strain / per_step));
    std::int64_t remaining = static_cast<std::int64_t>(std::ceil((target - m.clock.strain) / per_step - 1e-9));
    while (remaining > 0) {
      const std::int64_t k = std::min(per_sample, remaining);
      m.run_steps(k, true);
      remaining -= k;
      take_sample();
    }
  } else {
    // Whole sampling intervals (T / per_period, a whole number of steps) until
    // Gamma reaches the target; Gamma is exact, so the count is too.
    const std::int64_t per_sample = m.time_step.steps_per_sample;
    const double slack = 1e-9 * std::max(1.0, target);
    while (m.clock.strain < target - slack) {
      m.run_steps(per_sample, true);
      take_sample();
    }
  }
}

void Replica::step(std::int64_t n) { impl_->run_steps(n, false); }

Sample Replica::sample() const {
  const auto& m = *impl_;
  if (m.contacts_step == m.clock.step) return m.measure(m.snapshot());
  // No contacts recorded at this step: re-evaluate the forces on copies, so
  // the live spring history is not advanced by looking.
  PairSystem scratch = m.sys;
  ShearWalls w = m.walls;
  std::vector<ContactRecord> rec, hydro;
  std::visit([&](const auto& l) {
    scratch.zero_forces();
    scratch.add_contact_forces(l, StepContext{m.dt}, ContactRecorder{&rec});
  }, m.law);
  if (m.lubricated && !m.preparing()) m.add_lubrication(scratch.p, scratch.box, scratch.list.pairs(), &hydro);
  w.collect_top_force(scratch.p);
  return m.measure(Snapshot{scratch.p, scratch.box, w, rec, m.clock.shear_rate, !m.overdamped, m.lubricated ? &hydro : nullptr});
}

// Under an oscillatory drive the mean-velocity profile over the window
// averages the two directions of shear to about zero: its slope, and the
// local I(y) and spin over rate built on it, would be noise presented as
// numbers. They are NaN (vx itself is kept: it shows a net drift, if any).
Profiles Replica::profiles() const {
  Profiles out = impl_->profiles.result();
  if (impl_->scene.drive.kind == DriveKind::oscillatory)
    for (auto* f : {&out.shear_rate, &out.inertial_number, &out.omega_over_rate})
      std::fill(f->begin(), f->end(), std::numeric_limits<double>::quiet_NaN());
  return out;
}

ParticleState Replica::state() const {
  const auto& m = *impl_;
  const auto& p = m.sys.p;
  ParticleState s;
  s.box_x = m.sys.box.lx;
  s.y_bottom = m.walls.y_bottom;
  s.y_top = m.walls.y_top;
  s.lees_edwards = m.lees_edwards;
  s.lees_edwards_offset = m.lees_edwards ? m.sys.box.offset : 0.0;
  s.time = m.clock.time;
  s.strain = m.clock.strain;
  s.step = m.clock.step;
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  for (std::size_t i : order) {
    s.id.push_back(p.id[i]);
    s.species.push_back(p.species[i]);
    s.group.push_back(static_cast<std::uint8_t>(p.group(i)));
    s.x.push_back(p.x[i]);
    s.y.push_back(p.y[i]);
    s.vx.push_back(p.vx[i]);
    s.vy.push_back(p.vy[i]);
    s.radius.push_back(p.radius[i]);
    if (p.ellipses) s.minor_radius.push_back(p.minor[i]);
    s.theta.push_back(p.theta[i]);
    s.omega.push_back(p.omega[i]);
  }
  return s;
}

const RunCounters& Replica::counters() const { return impl_->counters; }
const Scene& Replica::scene() const { return impl_->scene; }
double Replica::time_step() const { return impl_->dt; }
double Replica::strain() const { return impl_->clock.strain; }
double Replica::sampling_start() const { return impl_->sampling_start; }
double Replica::sampling_start_local_strain() const { return impl_->sampling_start_local_strain; }

double Replica::start_window_at(double strain) {
  auto& m = *impl_;
  if (m.block_samples == 0 || !std::isnan(m.sampling_start))
    throw std::logic_error("start_window_at: the window is not chosen after the run (sampling.start_strain is a "
                           "number) or is already chosen");
  auto first = std::find_if(m.profile_blocks.begin(), m.profile_blocks.end(),
                            [&](const Impl::ProfileBlock& b) { return b.strain >= strain - 1e-12; });
  if (first == m.profile_blocks.end()) return m.sampling_start;
  m.sampling_start = first->strain;
  m.sampling_start_local_strain = first->local_strain;
  for (auto b = first; b != m.profile_blocks.end(); ++b) m.profiles.merge(b->sums);
  m.profile_blocks.clear();
  return m.sampling_start;
}
double Replica::slowest_local_strain() const {
  return impl_->local_strain.slowest_bulk(impl_->walls, impl_->scene.sampling.wall_margin);
}
std::vector<double> Replica::local_strain() const {
  std::vector<double> out = impl_->local_strain.signed_strain();
  for (double& g : out) g = std::abs(g);
  return out;
}

}  // namespace rheo2d
