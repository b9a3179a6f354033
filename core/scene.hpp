#pragma once
// A fully resolved scene: every number the kernel needs, in reduced units.
// The driver fills this from TOML (with validation); tests and benchmarks fill
// it directly. Units: length = number-mean diameter <d> of the flowing
// particles, stress = imposed pressure P, mass = density x area (rho = 1), so
// the inertial time unit is sqrt(rho <d>^2 / P) = 1.
#include <cstdint>
#include <string>
#include <vector>

namespace rheo2d {

enum class SizeKind { mono, bidisperse, flat };
enum class ParticleShape { disc, ellipse };
enum class GravityKind { none, constant, linear };
// A restoring force per species that keeps a bidisperse mixture mixed
// (PHYSICS.md, Paper II; core/forces/restoring.hpp). harmonic: the Harmonic
// method, F_b proportional to the bulk segregation y_b - y_s; profile: a
// given F_b(y) on the profile bins (the Iterative method's iterates); test:
// F_b(y) proportional to the local gravity.
enum class RestoringKind { none, harmonic, profile, test };
enum class DynamicsKind { inertial, overdamped };
enum class FluidKind { none, stokes };
// Stokes force prefactor K_F: 3 pi eta_f (source: lengths in <d>, no size
// dependence) or 3 pi eta_f d_i (diameter). See core/fluid/stokes_drag.hpp.
enum class DragScaling { source, diameter };
// Ellipse drag prefactors: the source's literal 6 pi eta_f and 8 pi eta_f a b
// (source), or their halves, which make alpha = 1 exactly the disc (disc).
enum class EllipseDragPrefactor { source, disc };
enum class DriveKind { steady, oscillatory };
enum class RateControl { inertial_number, viscous_number };
enum class PreparationKind { random, presheared };
// The wall rows' particles: of the flowing particles' shape (PHYSICS.md:
// "a row of particles of the same kind as the flowing ones"; ellipses lie at
// random orientations, a rough row) or discs whatever the flowing shape.
enum class WallShape { flowing, disc };
// Contact laws (core/contact/contact_law.hpp resolves them from its table).
// linear: spring-dashpot f_n = k_n delta + zeta_n d(delta)/dt; hertz: f_n
// grows as delta^{3/2} with Tsuji's damping (contact/hertz_spring_dashpot.hpp).
enum class NormalLaw { linear, hertz };
// coulomb_spring: Cundall-Strack spring with history and Coulomb cap; none:
// no tangential force and no history. friction = 0 resolves to none whatever
// is asked; none with friction > 0 is refused (a friction nothing applies).
enum class TangentialLaw { coulomb_spring, none };
// walls: rough walls top and bottom, pressure imposed on the top one.
// lees_edwards: periodic in y with sheared images, no walls, the packing
// fraction fixed (bulk rheology; pressure is then measured, not imposed).
enum class Boundary { walls, lees_edwards };
// integration.accuracy: the time steps a scene file gets when it does not
// set them (time_step.hpp accuracy_time_steps; docs/trade-off.md).
enum class Accuracy { fast, standard, precise };

struct SizeSpec {
  // Ellipses: semi-axes a = (d/2) sqrt(alpha), b = (d/2) / sqrt(alpha), d the
  // diameter of the disc of equal area (so "diameter" below, and the length
  // unit <d>, are equal-area diameters; a flat polydispersity in d is one in
  // the major axis at fixed alpha). Wall particles: see WallSpec::shape.
  ParticleShape shape = ParticleShape::disc;
  double aspect_ratio = 3.0;        // alpha = a / b (ellipses)
  SizeKind kind = SizeKind::bidisperse;
  double size_ratio = 1.4;          // d_big / d_small (bidisperse)
  double big_area_fraction = 0.5;   // psi_b: area of big / total area (bidisperse)
  double polydispersity = 0.0;      // flat: d uniform in <d>(1 +- p)
  bool operator==(const SizeSpec&) const = default;
};

struct ContactSpec {
  NormalLaw normal = NormalLaw::linear;
  TangentialLaw tangential = TangentialLaw::coulomb_spring;
  // normal stiffness k_n / P (2D: both force/length); hertz: the secant
  // stiffness f_n / delta at the overlap delta_* = P <d> / k_n
  double kn_over_P = 1e4;
  double kt_over_kn = 0.5;   // tangential stiffness ratio
  double restitution = 0.1;  // normal (and tangential) restitution e in (0,1]
  double friction = 0.4;     // Coulomb coefficient mu_p; 0 => no history at all
  // The dashpot can make f_n attractive near separation; by default it is
  // clamped to f_n >= 0 (as many DEM codes do; LAMMPS's granular styles only
  // with limit_damping).
  bool clamp_normal = true;
  bool operator==(const ContactSpec&) const = default;
};

struct CellSpec {
  Boundary boundary = Boundary::walls;
  int n_particles = 1000;        // flowing particles
  double width = 40.0;           // L_x in <d>; periodic in x
  // Lees–Edwards: the area fraction, fixed; the height is L_y = particle area
  // / (phi L_x). The stress unit P is then a reference (k_n / P sets the
  // stiffness, I = gamma_dot <d> / sqrt(P / rho) the shear rate) and the
  // pressure is measured.
  double packing_fraction = 0.83;
  // Particles start on a jittered lattice filling the gap that this packing
  // fraction gives, with radii shrunk so none overlap; they swell to full size
  // under P. Close to the packing's final value, compaction is short.
  double insertion_packing = 0.8;
  bool operator==(const CellSpec&) const = default;
};

struct WallSpec {
  WallShape shape = WallShape::flowing;
  double top_mass_factor = 1.0;  // top-wall mass / mass of its own row of particles (inertial)
  // Overdamped: the top wall moves in y at v = (F_y - P L_x) / xi with
  // xi = drag_factor * (sum of its particles' Stokes force coefficients).
  // It must relax faster than the flow: a wall left without contacts after a
  // reversal moves at P / (drag_factor K_F), at drag_factor = 1 ~25 times slower
  // than the shear velocity gamma_dot0 H of a small-amplitude oscillation at
  // J' = 0.1. It must also stay stable: its contact mode relaxes at
  // ~1.5 k_n n_top / xi, which bounds the step (time_step.hpp). 0.1 does both
  // at the default step; the numbers are in docs/scene-reference.md [walls].
  double drag_factor = 0.1;
  bool operator==(const WallSpec&) const = default;
};

// How the particles move between contacts.
//   inertial:   Newton's equations, velocity Verlet (dry granular media; with
//               fluid.kind = "stokes" the drag is an explicit force).
//   overdamped: no inertia; each step solves force and torque balance
//               F_drag(u, omega) + sum f = 0 for u and omega (suspensions).
struct DynamicsSpec {
  DynamicsKind kind = DynamicsKind::inertial;
  bool operator==(const DynamicsSpec&) const = default;
};

// The unresolved fluid (PHYSICS.md section 3): the imposed linear shear flow
// u_inf = gamma_dot(t) (y - y_bot) x_hat, omega_inf = -gamma_dot / 2, acting
// through Stokes drag (core/fluid/stokes_drag.hpp) and optional lubrication.
struct FluidSpec {
  FluidKind kind = FluidKind::none;
  double viscosity = 1.0;  // eta_f in units sqrt(rho P) <d>; overdamped: sets the time unit eta_f / P
  DragScaling drag_scaling = DragScaling::source;
  EllipseDragPrefactor ellipse_prefactor = EllipseDragPrefactor::source;
  bool lubrication = false;            // pair lubrication (off by default, as in the source)
  double lubrication_regularisation = 0.05;  // delta in <d>: forces ~ 1 / (h + delta)
  bool operator==(const FluidSpec&) const = default;
};

struct DriveSpec {
  // Plane shear: the top wall moves at U = gamma_dot(t) * H (bottom fixed), so
  // gamma_dot = U/H stays as set while the gap H breathes under pressure.
  // steady:      gamma_dot constant.
  // oscillatory: gamma(t) = amplitude sin(omega t), gamma_dot = gamma_dot0 cos(omega t),
  //              gamma_dot0 = omega * amplitude; the numbers below are then the
  //              shear-rate-weighted ones, J' = eta_f gamma_dot0 pi / (4 P) and
  //              I' = gamma_dot0 (pi / 4) <d> / sqrt(P / rho).
  DriveKind kind = DriveKind::steady;
  RateControl control = RateControl::inertial_number;  // which number sets gamma_dot
  double inertial_number = 0.1;  // I = gamma_dot <d> / sqrt(P/rho)
  double viscous_number = 0.01;  // J = eta_f gamma_dot / P (needs a fluid)
  double amplitude = 0.1;        // oscillatory strain amplitude gamma_0
  bool operator==(const DriveSpec&) const = default;
};

struct GravitySpec {
  GravityKind kind = GravityKind::none;
  double g_star = 0.0;  // pi rho <d> |g| / (4 P); for linear, at the bottom wall
  bool operator==(const GravitySpec&) const = default;
};

// Paper II's restoring force, applied in the sheared run only.
struct RestoringSpec {
  RestoringKind kind = RestoringKind::none;
  double stiffness = 0.6;  // K_r in F_b = -K_r P (y_b - y_s) N / N_b (harmonic)
  // profile: F_b in P <d> per profile bin, bottom to top (profile_bins(scene) values).
  std::vector<double> force_big;
  // test: F*_b, F_b(y) = F*_b m_b |g(y)| (signed: < 0 pushes big discs down).
  double reduced_force = 0.0;
  bool operator==(const RestoringSpec&) const = default;
};

struct IntegrationSpec {
  Accuracy accuracy = Accuracy::standard;  // what the scene reader fills dt_over_tc/tv from
  double dt_over_tc = 0.02;    // inertial: dt / t_c of the lightest (small-small) pair
  double dt_over_tv = 0.05;    // overdamped: dt / t_v, t_v = K_F / k_n the spring-drag relaxation time
  double skin = 0.3;           // Verlet skin in <d>
  int reorder_every = 20;      // reorder particles in cell order every n list builds (0: never)
  int health_every = 200;      // numerical health check every n steps
  bool operator==(const IntegrationSpec&) const = default;
};

struct PreparationSpec {
  // random: random positions and orientations, settled at rest under P.
  // presheared: then steady shear in the scene's dynamics, at the scene's
  // number taken as a steady one, to preshear_strain; the drive stops and the
  // packing settles again as before, keeping the order the shear made
  // (aligned ellipses).
  PreparationKind kind = PreparationKind::random;
  double preshear_strain = 5.0;
  double damping = 1.0;        // background damping rate (units sqrt(P/rho)/<d>) while settling
  double swell_time = 10.0;    // time over which radii grow from their start to full size
  double rest_kinetic = 1e-8;  // at rest: kinetic energy per particle / (P <d>^2) below this
  double rest_force = 1e-3;    // ... and the top wall's net force below this fraction of P L_x
  double max_time = 400.0;     // give up settling after this time
  bool operator==(const PreparationSpec&) const = default;
};

struct SamplingSpec {
  // Strains are accumulated, Gamma = int |gamma_dot| dt (= gamma for steady
  // shear; 4 gamma_0 per period for oscillatory shear).
  double total_strain = 10.0;   // strain to run after preparation
  double start_strain = 3.0;    // steady-state averages start here
  // start_strain = "auto" (steady drive): the window starts where the
  // start-up transient ends, decided from the run's series after it
  // (driver/replica_run.hpp); start_strain is then not used.
  bool auto_start = false;
  double every_strain = 0.02;   // steady drive: time-series sample interval in strain
  int per_period = 40;          // oscillatory drive: samples per period (evenly in time)
  double bin_width = 1.0;       // profile bin width in <d>
  double wall_margin = 2.0;     // bulk = gap minus this distance from each wall line
  // > 0 (steady drive between walls): averages start only once also the
  // local strain at the slowest-sheared bulk height has reached this.
  double start_local_strain = 0.0;
  bool operator==(const SamplingSpec&) const = default;
};

struct Scene {
  std::string name = "scene";
  SizeSpec sizes;
  ContactSpec contact;
  CellSpec cell;
  WallSpec walls;
  DynamicsSpec dynamics;
  FluidSpec fluid;
  DriveSpec drive;
  GravitySpec gravity;
  RestoringSpec restoring;
  IntegrationSpec integration;
  PreparationSpec preparation;
  SamplingSpec sampling;
  bool operator==(const Scene&) const = default;
};

}  // namespace rheo2d
