#pragma once
// Overdamped dynamics with lubrication (PHYSICS.md §3). Lubrication couples
// the velocities, so the explicit drag balance becomes a linear system for
// the flowing discs' U = (u_x, u_y, omega) per particle (unknowns 3i..3i+2):
//   D (U_inf - U) + F_lub(U) + F_other = 0   <=>   A U = b,
//   A = D + sum over lubricated pairs of B^T C B,   b = D U_inf + F_other - (wall terms),
// D the disc Stokes drag (DiscDrag), U_inf the imposed shear flow at each
// centre, C = diag(c_n, c_t) and B the pair rows of lubrication.hpp, F_other
// what is already accumulated in p.fx, p.fy, p.torque (contacts, walls,
// external fields). Pairs with a wall particle add to the flowing disc's
// diagonal block and move the wall's known velocity into b. A is symmetric
// and, with D > 0, positive definite: conjugate gradient (Jacobi
// preconditioned), warm-started from the stored velocities, which change
// little from step to step.
//
// Without any lubricated pair the solve is the explicit drag solution
// (DiscDrag::solve_velocity), bit for bit. Storage (triplets, matrix,
// vectors) is reused: while the set of interacting pairs stays the same, the
// matrix is refilled in place instead of being rebuilt.
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "fluid/lubrication.hpp"
#include "fluid/stokes_drag.hpp"
#include "neighbors/pair_list.hpp"
#include "particles.hpp"

namespace rheo2d {

class ResistanceSolver {
 public:
  using Matrix = Eigen::SparseMatrix<double>;

  struct Stats {
    int iterations = 0;
    double relative_residual = 0;  // |b - A U| / |b|, Eigen's measure
    bool converged = false;
  };

  // Solves for the flowing particles' velocities and writes them into p.vx,
  // p.vy, p.omega; wall velocities and p.fx, p.fy, p.torque are read only.
  // tolerance is the relative residual target. If CG does not converge
  // within max_iterations the last iterate is written anyway and
  // converged = false: the caller decides whether that is fatal.
  Stats solve(ParticleStore& p, const Box& box, const PairList& list, const ImposedShearFlow& flow,
              const StokesDragParams& drag, const LubricationParams& lub, double tolerance = 1e-10,
              int max_iterations = 1000);

  // The assembly alone (solve calls it), exposed with the results for tests.
  void assemble(const ParticleStore& p, const Box& box, const PairList& list,
                const ImposedShearFlow& flow, const StokesDragParams& drag,
                const LubricationParams& lub);
  const Matrix& matrix() const { return a_; }
  const Eigen::VectorXd& rhs() const { return b_; }
  std::size_t lubricated_pairs() const { return pairs_; }

 private:
  void push_block(int row, int col, const double (&k)[6][6], int a0, int b0);

  std::vector<Eigen::Triplet<double>> triplets_;
  std::vector<std::int64_t> keys_;   // row * dim + col per triplet, of the pattern in a_
  std::vector<Eigen::Index> slots_;  // each triplet's position in a_'s values
  Matrix a_;
  Eigen::VectorXd b_, u_;
  std::size_t pairs_ = 0;
  Eigen::ConjugateGradient<Matrix, Eigen::Lower | Eigen::Upper> cg_;
};

}  // namespace rheo2d
