#include "fluid/resistance_solver.hpp"

#include <algorithm>
#include <array>

namespace rheo2d {

namespace {

// c_n b_n b_n^T + c_t b_t b_t^T over (v_i, omega_i, v_j, omega_j): the same
// rows add_lubrication_forces applies, so A and the explicit forces agree.
void pair_resistance(const LubricatedPair& q, double (&k)[6][6]) {
  const std::array<double, 6> bn = q.normal_row(), bt = q.tangential_row();
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      k[a][b] = q.c.normal * bn[a] * bn[b] + q.c.tangential * bt[a] * bt[b];
}

}  // namespace

void ResistanceSolver::push_block(int row, int col, const double (&k)[6][6], int a0, int b0) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) triplets_.emplace_back(row + a, col + b, k[a0 + a][b0 + b]);
}

void ResistanceSolver::assemble(const ParticleStore& p, const Box& box, const PairList& list,
                                const ImposedShearFlow& flow, const StokesDragParams& drag,
                                const LubricationParams& lub) {
  const std::size_t nf = p.n_flowing;
  const Eigen::Index dim = static_cast<Eigen::Index>(3 * nf);
  triplets_.clear();
  b_.resize(dim);
  for (std::size_t i = 0; i < nf; ++i) {
    const DiscDrag law = DiscDrag::make(drag, 2.0 * p.radius[i]);
    const Eigen::Vector2d u = flow.u(p.x[i], p.y[i]);
    const int r = static_cast<int>(3 * i);
    triplets_.emplace_back(r, r, law.force_coeff);
    triplets_.emplace_back(r + 1, r + 1, law.force_coeff);
    triplets_.emplace_back(r + 2, r + 2, law.torque_coeff);
    b_[r] = law.force_coeff * u.x() + p.fx[i];
    b_[r + 1] = law.force_coeff * u.y() + p.fy[i];
    b_[r + 2] = law.torque_coeff * flow.omega() + p.torque[i];
  }

  pairs_ = 0;
  for_each_lubricated_pair(p, box, list, lub, [&](const LubricatedPair& q) {
    ++pairs_;
    double k[6][6];
    pair_resistance(q, k);
    const bool fi = q.i < nf, fj = q.j < nf;
    const int ri = static_cast<int>(3 * q.i), rj = static_cast<int>(3 * q.j);
    if (fi) push_block(ri, ri, k, 0, 0);
    if (fj) push_block(rj, rj, k, 3, 3);
    if (fi && fj) {
      push_block(ri, rj, k, 0, 3);
      push_block(rj, ri, k, 3, 0);
      return;
    }
    // A wall partner's velocity is known: its coupling is a load on the flowing disc.
    const std::uint32_t w = fi ? q.j : q.i;
    const int row = fi ? ri : rj, af = fi ? 0 : 3, aw = fi ? 3 : 0;
    const double uw[3] = {p.vx[w], p.vy[w], p.omega[w]};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) b_[row + a] -= k[af + a][aw + b] * uw[b];
  });

  // Refill in place while the pattern (the triplet sequence) is unchanged;
  // setFromTriplets would reallocate the matrix every step.
  auto key = [dim](const Eigen::Triplet<double>& t) {
    return static_cast<std::int64_t>(t.row()) * dim + t.col();
  };
  bool same = a_.rows() == dim && a_.isCompressed() && keys_.size() == triplets_.size();
  for (std::size_t t = 0; same && t < triplets_.size(); ++t) same = keys_[t] == key(triplets_[t]);
  if (same) {
    double* values = a_.valuePtr();
    std::fill(values, values + a_.nonZeros(), 0.0);
    for (std::size_t t = 0; t < triplets_.size(); ++t) values[slots_[t]] += triplets_[t].value();
    return;
  }
  a_.resize(dim, dim);
  a_.setFromTriplets(triplets_.begin(), triplets_.end());
  keys_.resize(triplets_.size());
  slots_.resize(triplets_.size());
  const int* outer = a_.outerIndexPtr();
  const int* inner = a_.innerIndexPtr();
  for (std::size_t t = 0; t < triplets_.size(); ++t) {
    const auto& tr = triplets_[t];
    keys_[t] = key(tr);
    slots_[t] =
        std::lower_bound(inner + outer[tr.col()], inner + outer[tr.col() + 1], tr.row()) - inner;
  }
}

ResistanceSolver::Stats ResistanceSolver::solve(ParticleStore& p, const Box& box,
                                                const PairList& list, const ImposedShearFlow& flow,
                                                const StokesDragParams& drag,
                                                const LubricationParams& lub, double tolerance,
                                                int max_iterations) {
  assemble(p, box, list, flow, drag, lub);
  const std::size_t nf = p.n_flowing;
  if (pairs_ == 0) {
    // A is diagonal: CG would reproduce this only to rounding.
    for (std::size_t i = 0; i < nf; ++i) {
      const DiscDrag law = DiscDrag::make(drag, 2.0 * p.radius[i]);
      const RigidVelocity v =
          law.solve_velocity(flow_at(flow, p.x[i], p.y[i]), {{p.fx[i], p.fy[i]}, p.torque[i]});
      p.vx[i] = v.u.x();
      p.vy[i] = v.u.y();
      p.omega[i] = v.omega;
    }
    return {0, 0.0, true};
  }

  u_.resize(b_.size());
  for (std::size_t i = 0; i < nf; ++i) {
    u_[3 * i] = p.vx[i];
    u_[3 * i + 1] = p.vy[i];
    u_[3 * i + 2] = p.omega[i];
  }
  cg_.setTolerance(tolerance);
  cg_.setMaxIterations(max_iterations);
  cg_.compute(a_);
  u_ = cg_.solveWithGuess(b_, u_);
  for (std::size_t i = 0; i < nf; ++i) {
    p.vx[i] = u_[3 * i];
    p.vy[i] = u_[3 * i + 1];
    p.omega[i] = u_[3 * i + 2];
  }
  return {static_cast<int>(cg_.iterations()), cg_.error(), cg_.info() == Eigen::Success};
}

}  // namespace rheo2d
