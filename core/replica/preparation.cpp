// Preparation: the particles' draw and the wall rows, the lattice, the
// swelling to full size at fixed volume, the settling under P and the
// optional preshear; it ends in the shearing phase at t = 0.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "integrators/overdamped.hpp"
#include "replica/impl.hpp"
#include "size_distribution.hpp"

namespace rheo2d {

Replica::Impl::Impl(const Scene& s, std::uint64_t seed)
    : scene(s), law(FrictionlessDiscs{}), rng(seed),
      profiles(profile_bins(s)),
      local_strain(profiles.bins()) {
  if (s.sampling.start_local_strain > 0 &&
      (s.drive.kind != DriveKind::steady || s.cell.boundary == Boundary::lees_edwards))
    throw std::invalid_argument("sampling.start_local_strain > 0 needs a steady drive between walls");
  tracks_local_strain = s.drive.kind == DriveKind::steady && s.cell.boundary != Boundary::lees_edwards;
  if (s.sampling.auto_start) {
    if (s.drive.kind != DriveKind::steady || s.sampling.start_local_strain > 0)
      throw std::invalid_argument("sampling.start_strain = \"auto\" needs a steady drive and start_local_strain = 0");
    // At most ~100 blocks over the run (the window's start is then placed
    // within 1 % of the run after the transient's end), of a multiple of
    // the 5 samples of MSER-5's batches.
    const double samples = std::ceil(s.sampling.total_strain / s.sampling.every_strain);
    block_samples = 5 * std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(samples / 500.0)));
  }
  set_up();
}

int profile_bins(const Scene& s) {
  const double phi = s.cell.boundary == Boundary::lees_edwards ? s.cell.packing_fraction : 0.8;
  const double gap = nominal_gap(s.sizes, s.cell.n_particles, s.cell.width, phi);
  return std::max(1, static_cast<int>(std::lround(gap / s.sampling.bin_width)));
}

void Replica::Impl::set_up() {
  const double P = 1.0;  // stress unit
  walls.pressure = P;
  lees_edwards = scene.cell.boundary == Boundary::lees_edwards;
  sys.box = Box(scene.cell.width);
  sys.list = VerletList(scene.integration.skin);
  sys.reorder_every = scene.integration.reorder_every;

  const int n = scene.cell.n_particles;
  SizeDraw flow = draw_flowing_sizes(scene.sizes, n, rng);
  // Lees–Edwards: no wall rows; the walls object stays, particle-less and
  // held, as the box's y-range (y_bottom = 0, y_top = L_y) for the observables.
  SizeDraw bottom = lees_edwards ? SizeDraw{} : draw_wall_row(scene.sizes, sys.box.lx, rng);
  SizeDraw top = lees_edwards ? SizeDraw{} : draw_wall_row(scene.sizes, sys.box.lx, rng);
  auto& p = sys.p;
  p.resize(n + bottom.diameter.size() + top.diameter.size());
  p.n_flowing = n;
  p.n_bottom = bottom.diameter.size();
  p.n_top = top.diameter.size();

  // A row tiles L_x: discs side by side (the draw sums to L_x); ellipses at
  // random orientations, each spanning 2 X = 2 sqrt(a^2 cos^2 + b^2 sin^2) in
  // x, rescaled so the spans sum to L_x (neighbours touch at most).
  p.ellipses = scene.sizes.shape == ParticleShape::ellipse;
  const bool ellipse_walls = p.ellipses && scene.walls.shape == WallShape::flowing;
  auto fill_row = [&](const SizeDraw& row, std::size_t begin, std::vector<double>& x0) {
    std::vector<double> half_span(row.diameter.size());
    double span = 0;
    for (std::size_t k = 0; k < row.diameter.size(); ++k) {
      const std::size_t i = begin + k;
      p.species[i] = row.species[k];
      if (ellipse_walls) {
        const SemiAxes ax = semi_axes(scene.sizes, row.diameter[k]);
        p.theta[i] = rng.uniform(0.0, std::numbers::pi);
        const double c = std::cos(p.theta[i]), s = std::sin(p.theta[i]);
        p.radius[i] = ax.a;
        p.minor[i] = ax.b;
        half_span[k] = std::sqrt(ax.a * ax.a * c * c + ax.b * ax.b * s * s);
      } else {
        p.radius[i] = p.minor[i] = half_span[k] = 0.5 * row.diameter[k];
      }
      span += 2 * half_span[k];
    }
    const double scale = ellipse_walls ? sys.box.lx / span : 1.0;  // disc rows are drawn to sum to L_x
    double x = 0;
    for (std::size_t k = 0; k < row.diameter.size(); ++k) {
      const std::size_t i = begin + k;
      p.radius[i] *= scale;
      p.minor[i] *= scale;
      p.mass[i] = std::numbers::pi * p.radius[i] * p.minor[i];
      x0.push_back(x + scale * half_span[k]);
      x += 2 * scale * half_span[k];
    }
  };
  fill_row(bottom, p.bottom_begin(), walls.x0_bottom);
  fill_row(top, p.top_begin(), walls.x0_top);
  double top_row_mass = 0;
  for (std::size_t i = p.top_begin(); i < p.size(); ++i) top_row_mass += p.mass[i];
  walls.mass_top = scene.walls.top_mass_factor * top_row_mass;

  for (int i = 0; i < n; ++i) {
    const SemiAxes ax = semi_axes(scene.sizes, flow.diameter[i]);
    p.radius[i] = ax.a;
    p.minor[i] = ax.b;
    p.species[i] = flow.species[i];
    p.mass[i] = std::numbers::pi * ax.a * ax.b;  // = pi d^2 / 4 for both shapes
    p.inv_mass[i] = 1.0 / p.mass[i];
    p.inv_inertia[i] = 4.0 / (p.mass[i] * (ax.a * ax.a + ax.b * ax.b));  // I = m (a^2 + b^2) / 4 (disc: m r^2 / 2)
    p.theta[i] = rng.uniform(0.0, 2.0 * std::numbers::pi);
  }
  for (std::size_t i = 0; i < p.size(); ++i) p.id[i] = static_cast<std::uint32_t>(i);

  // The rows' thickness: twice the largest vertical semi-extent.
  double wall_dmax = 0;
  for (std::size_t i = p.n_flowing; i < p.size(); ++i) {
    const double a = p.radius[i], b = p.minor[i], c = std::cos(p.theta[i]), s = std::sin(p.theta[i]);
    wall_dmax = std::max(wall_dmax, 2 * std::sqrt(a * a * s * s + b * b * c * c));
  }
  if (lees_edwards) {
    double area = 0;
    for (int i = 0; i < n; ++i) area += p.mass[i];  // rho = 1: mass = area
    sys.box = Box::lees_edwards(scene.cell.width, area / (scene.cell.width * scene.cell.packing_fraction));
  }
  place_on_lattice(flow, wall_dmax);
  swelling.now = swelling.built = swelling.start;
  swelling.largest_full_diameter = 2.0 * semi_axes(scene.sizes, *std::max_element(flow.diameter.begin(), flow.diameter.end())).a;

  // Time step from the lightest flowing pair (time_step.hpp, shared with the
  // scene validator).
  const double d_small = *std::min_element(flow.diameter.begin(), flow.diameter.end());
  time_step = choose_time_step(scene, d_small);
  preparation_step = preparation_time_step(scene, d_small);
  law = select_contact_law(scene.contact, P);
  scene_drive = make_shear_drive(scene);
  Scene steady = scene;
  steady.drive.kind = DriveKind::steady;
  preshear_drive = make_shear_drive(steady);
  overdamped = scene.dynamics.kind == DynamicsKind::overdamped;
  with_fluid = scene.fluid.kind == FluidKind::stokes;
  fluid = stokes_drag_params(scene.fluid);
  if (p.ellipses) ellipse_drag = ellipse_drag_coefficients(scene.sizes.aspect_ratio);
  top_wall_drag = scene.walls.drag_factor * stokes_force_coefficient_sum(p, p.top_begin(), p.size(), fluid);
  lubricated = with_fluid && scene.fluid.lubrication;
  lubrication = {scene.fluid.viscosity, scene.fluid.lubrication_regularisation};
  if (lubricated)
    sys.list = VerletList(scene.integration.skin,
                          lubrication_reach(lubrication, std::max(swelling.largest_full_diameter, wall_dmax)));

  health.min_gap = 0.3 * std::accumulate(p.mass.begin(), p.mass.begin() + n, 0.0) / sys.box.lx;
  health.max_overlap_fraction = 0.2;
  health.max_step_displacement = 0.25 * scene.integration.skin;
  health.rate_key = scene.drive.control == RateControl::inertial_number ? "drive.inertial_number" : "drive.viscous_number";
  enter(Phase::built);
}

// Flowing particles on a jittered lattice spanning the gap they would fill at
// the insertion packing fraction, in random order, with radii shrunk by
// swelling.start so that no two overlap; prepare() swells them back.
void Replica::Impl::place_on_lattice(const SizeDraw& sizes, double wall_dmax) {
  auto& p = sys.p;
  const int n = static_cast<int>(p.n_flowing);
  // Spaced by bounding circles (2a = d sqrt(alpha) for ellipses).
  const double bound = 2.0 * semi_axes(scene.sizes, 1.0).a;
  const double dmax = bound * *std::max_element(sizes.diameter.begin(), sizes.diameter.end());
  const double lx = sys.box.lx;
  double area = 0;
  for (int i = 0; i < n; ++i) area += p.mass[i];  // rho = 1: mass = area
  // Lees–Edwards: the lattice fills the box (y_top = L_y below).
  const double fill = lees_edwards ? sys.box.ly : area / (lx * scene.cell.insertion_packing);
  // Square-ish cells: cols * rows >= n with cell aspect near 1.
  int cols = std::max(1, static_cast<int>(std::round(std::sqrt(n * lx / fill))));
  cols = std::min(cols, static_cast<int>(std::floor(lx / (0.5 * dmax))));
  const int rows = (n + cols - 1) / cols;
  const double sx = lx / cols, sy = fill / rows;
  swelling.start = std::min(1.0, 0.9 * std::min(sx, sy) / dmax);
  const double y0 = 0.5 * wall_dmax + 0.5 * sy;
  for (int i = 0; i < n; ++i) {
    const int row = i / cols, col = i % cols;
    const double d = swelling.start * bound * sizes.diameter[i];
    const double jx = 0.45 * std::max(0.0, sx - d), jy = 0.45 * std::max(0.0, sy - d);
    p.x[i] = sys.box.wrap((col + 0.5) * sx + rng.uniform(-jx, jx));
    p.y[i] = y0 + row * sy + rng.uniform(-jy, jy);
    swelling.full_radius.push_back(p.radius[i]);
    swelling.full_minor.push_back(p.minor[i]);
    p.radius[i] *= swelling.start;
    p.minor[i] *= swelling.start;
  }
  walls.y_bottom = 0.0;
  walls.y_top = y0 + (rows - 1) * sy + 0.5 * sy + 0.5 * wall_dmax;
  walls.vy_top = 0.0;
  walls.x_shift = 0.0;
}

// Radii at preparation time t (linear growth to full size at swell_time).
// Growth eats into the Verlet skin like a displacement, so the list is rebuilt
// once the radii have grown by a tenth of it.
void Replica::Impl::swell_to(double t) {
  const double target = t >= scene.preparation.swell_time
                            ? 1.0
                            : swelling.start + (1.0 - swelling.start) * t / scene.preparation.swell_time;
  if (target <= swelling.now) return;
  auto& p = sys.p;
  for (std::size_t i = 0; i < p.n_flowing; ++i) {
    p.radius[i] = swelling.full_radius[p.id[i]] * target;
    p.minor[i] = swelling.full_minor[p.id[i]] * target;
  }
  swelling.now = target;
  // A pair's gap shrinks by both growths: at most (target - built) * d_max.
  sys.skin_consumed = (target - swelling.built) * swelling.largest_full_diameter;
  if (sys.skin_consumed > 0.1 * scene.integration.skin) {
    sys.rebuild(clock.shear_strain, walls.y_bottom, keeps_history());
    swelling.built = target;
  }
}

// Swell at fixed volume: the lattice start is already at about the final
// packing fraction, and a free wall would be thrown up by the swelling and
// need a long, creeping recompaction. Then release the wall to P and settle;
// a presheared preparation then shears steadily in the scene's own dynamics
// (its law and step), stops the walls and settles again.
void Replica::Impl::prepare() {
  const auto& prep = scene.preparation;
  enter(Phase::swelling);
  while (swelling.now < 1.0) {
    swell_to(clock.time);
    run_steps(1, false);
  }
  enter(Phase::settling);
  settle(prep.max_time, "after swelling");
  if (prep.kind == PreparationKind::presheared) {
    enter(Phase::preshearing);
    const auto steps = static_cast<std::int64_t>(std::ceil(prep.preshear_strain / (clock.shear_rate * dt)));
    run_steps(steps, false);
    enter(Phase::settling);
    settle(clock.time + prep.max_time, "after the preshear stopped");
  }
  enter(Phase::shearing);
  auto& p = sys.p;
  // Inertial: start from the affine profile u = gamma_dot (y - y_bot);
  // otherwise momentum must diffuse down from the top wall, a transient of
  // strain ~ H/<d>. Overdamped velocities follow from force balance in the
  // imposed flow at the first step.
  if (!overdamped)
    for (std::size_t i = 0; i < p.n_flowing; ++i) p.vx[i] += clock.shear_rate * (p.y[i] - walls.y_bottom);
  walls.place(p, sys.box, clock.shear_rate * walls.gap());  // the top row moves with the flow too
}

// Steps until at rest, or fails once the clock passes `deadline`; `stage`
// names the settling in the diagnosis, and what was still moving tells which
// criterion to relax.
void Replica::Impl::settle(double deadline, const char* stage) {
  const auto& prep = scene.preparation;
  const std::int64_t chunk = 200;
  const double lx = sys.box.lx;
  for (;;) {
    run_steps(chunk, false);
    const Sample s = measure_sample(snapshot(), 0.0);
    const double wall_force = std::abs(walls.net_force_y(lx)) / (walls.pressure * lx);
    const bool still = s.kinetic_energy < prep.rest_kinetic &&
                       (lees_edwards || (wall_force < prep.rest_force &&
                                         std::abs(walls.vy_top) < std::sqrt(prep.rest_kinetic)));
    if (still) return;
    if (clock.time > deadline) {
      std::ostringstream why;
      why << "preparation: the packing did not come to rest " << stage << " within preparation.max_time = "
          << prep.max_time << ": kinetic energy per particle " << s.kinetic_energy << " (rest_kinetic "
          << prep.rest_kinetic << ")";
      if (!lees_edwards)
        why << ", top wall's net force " << wall_force << " P L_x (rest_force " << prep.rest_force
            << "), its speed " << std::abs(walls.vy_top) << " (sqrt(rest_kinetic) "
            << std::sqrt(prep.rest_kinetic) << ")";
      throw failure(why.str(), "raise preparation.max_time or preparation.damping");
    }
  }
}

}  // namespace rheo2d
