#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a passing test suite: installs
# what is missing, builds everything (Release, warnings as errors) and runs
# ctest: unit, physics and extremes tests (a test labelled `slow` would be
# left out; the long validation runs are scenes in cases/).
#   SANITIZE=address,undefined tools/test.sh   unit and physics tests under ASan/UBSan (not the 4 longest)
#   SANITIZE=thread tools/test.sh              the scheduler, ensembles and sweep command under TSan
# TESTS='ctest arguments' replaces a leg's test selection (e.g. TESTS='-R Seam').
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/tools/setup.sh"
jobs=$(nproc)
if [ -n "${SANITIZE:-}" ]; then
  dir="$here/build/sanitize-${SANITIZE//,/-}"
  cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRHEO2D_SANITIZE="$SANITIZE" \
        -DRHEO2D_BENCH=OFF -DCMAKE_CXX_FLAGS=-Werror >/dev/null
  if [ "$SANITIZE" = thread ]; then
    # What runs threads: the TBB scheduler and ensembles (tests/parallel) and
    # the sweep command that drives them (tests/driver). Not the MPI test:
    # TSan reports OpenMPI's own lock order (mca_btl_tcp), not rheo2d's.
    cmake --build "$dir" -j"$jobs" --target test_parallel test_driver
    # shellcheck disable=SC2086
    ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" \
          ${TESTS:--R '(^|/)(SchedulerContract|TaskScheduler|EnsembleDeterminism|ScalarEnsemble|SeriesEnsemble|ProfileEnsemble|Seeds|FitEdgeCases|SweepCommand)\.' -E 'TwoMpiRanks'}
  else
    cmake --build "$dir" -j"$jobs"
    # Every unit and physics test but the four longest rheology validations
    # (2-8 minutes each under ASan; the Release leg checks their physics).
    # Under the sanitizers whole overdamped, lubricated and dense-ellipse
    # replicas then run in the unit tests only; the physics tests left are
    # dry discs (gravity, Lees–Edwards, segregation).
    # shellcheck disable=SC2086
    ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" \
          ${TESTS:--L 'unit|physics' -E '^(SuspensionRheology|EllipseStepLimit|GranularRheology|DiluteSuspension)\.'}
  fi
else
  dir="$here/build/release"
  cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DRHEO2D_TESTS=ON -DRHEO2D_BENCH=ON -DCMAKE_CXX_FLAGS=-Werror >/dev/null
  cmake --build "$dir" -j"$jobs"
  # shellcheck disable=SC2086
  ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" ${TESTS:--LE slow}
fi
