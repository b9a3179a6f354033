#pragma once
// Observables from one snapshot: the particle state plus the contact forces
// recorded during the last force evaluation.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "observables/sample.hpp"
#include "particles.hpp"
#include "walls/shear_walls.hpp"

namespace rheo2d {

// One touching pair: branch r = x_i - x_j (nearest image) and force F on i.
struct ContactRecord {
  std::uint32_t i, j;
  double rx, ry, fx, fy;
};

struct ContactRecorder {
  std::vector<ContactRecord>* out;
  void operator()(std::uint32_t i, std::uint32_t j, double rx, double ry, double fx, double fy) const {
    out->push_back({i, j, rx, ry, fx, fy});
  }
};

struct Snapshot {
  const ParticleStore& particles;
  const Box& box;
  const ShearWalls& walls;
  const std::vector<ContactRecord>& contacts;
  double shear_rate;      // gamma_dot now (signed under an oscillatory drive)
  bool inertial = true;   // false: overdamped, no kinetic stress
  // Pair forces that are not contacts (lubrication): in the stress, not in Z.
  const std::vector<ContactRecord>* hydrodynamic = nullptr;
};

// The local mean flow: mass-weighted mean velocity in bins of about
// `bin_width` across the gap. Velocity fluctuations (granular temperature,
// kinetic stress) are taken about it, so the mean shear profile itself never
// counts as agitation, whatever the size of the region averaged over.
struct MeanFlow {
  double y0 = 0, inv_width = 1;
  std::vector<double> ux, uy;
  std::size_t bin(double y) const;
};
MeanFlow mean_flow(const Snapshot& s, double bin_width);

// Per-strip sums over horizontal strips with the given edges (ascending).
// Particles contribute the part of their area inside a strip, contacts the
// part of their branch vector.
struct StripSums {
  std::vector<double> area, area_big, mass, m_vx, m_vy, m_omega;
  std::vector<double> kin_xx, kin_xy, kin_yy;            // sum w m dv dv
  std::vector<double> vir_xx, vir_yy, vir_xy, vir_yx;    // sum f r_a F_b
  std::vector<double> centres, contacts_of_centres, nonrattlers, contacts_of_nonrattlers;
  // d(y): sum of w and of w d over the particles, w the fraction of a
  // particle's area in the strip (number-weighted, split like the areas)
  std::vector<double> number_share, diameter_share;
  std::vector<double> strip_area;                        // L_x * height
};
StripSums strip_sums(const Snapshot& s, const std::vector<double>& edges, const MeanFlow& flow);

Sample measure_sample(const Snapshot& s, double wall_margin, double bin_width = 1.0);

class ProfileAccumulator {
 public:
  // `bins` across the gap, fixed for the run (and, chosen from the scene, the
  // same for every replica so profiles average across an ensemble); each bin
  // is a fraction 1/bins of the instantaneous gap.
  explicit ProfileAccumulator(int bins = 1) : bins_(bins) {}
  void add(const Snapshot& s);
  // Adds the samples of `other` (an accumulator of the same bins: one block of
  // a window that is chosen after the run, Replica::start_window_at).
  void merge(const ProfileAccumulator& other);
  Profiles result() const;
  int bins() const { return bins_; }
  std::int64_t samples() const { return n_; }

 private:
  int bins_;
  std::int64_t n_ = 0;
  double gap_sum_ = 0, pressure_ = 1;
  StripSums sum_;
  OrientationPdf pdf_sum_{};  // ellipses: sum of the samples' orientation pdfs
  std::int64_t pdf_n_ = 0;
};

// The local strain across the gap, for the steady-state criterion of
// gravity flows (PHYSICS.md section 5: sample once the strain at the
// slowest-sheared height exceeds a threshold). Per bin (`bins` across the
// instantaneous gap, the profile bins), the signed time integral of the
// instantaneous mean shear rate d<vx>/dy: at every sample the mass-weighted
// mean vx of the flowing particles centred in each bin, differenced centrally
// (one-sided at the ends) over the bin spacing, times the time since the
// previous sample. Signed, so that velocity noise averages out of the
// integral; its magnitude is the strain. Steady drive only (an oscillating
// flow strains back and forth: its signed integral does not grow).
class LocalStrain {
 public:
  explicit LocalStrain(int bins = 1) : strain_(static_cast<std::size_t>(std::max(1, bins)), 0.0) {}
  // Adds d<vx>/dy of the snapshot times `interval`. A bin whose stencil has an
  // empty bin gets nothing from this snapshot.
  void add(const Snapshot& s, double interval);
  const std::vector<double>& signed_strain() const { return strain_; }
  // The smallest |strain| over the bins whose centres (in the gap of `walls`)
  // lie in walls.bulk(wall_margin), i.e. at the slowest-sheared bulk height;
  // NaN if no bin centre lies in the bulk.
  double slowest_bulk(const ShearWalls& walls, double wall_margin) const;

 private:
  std::vector<double> strain_;
};

}  // namespace rheo2d
