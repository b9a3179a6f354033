#include "process_group.hpp"

#include <cstdlib>

#ifdef RHEO2D_WITH_MPI
#include <mpi.h>
#endif

namespace rheo2d {

namespace {
const ProcessGroup* g_current = nullptr;

[[maybe_unused]] bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}
}  // namespace

ProcessGroup::ProcessGroup([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
#ifdef RHEO2D_WITH_MPI
  if (launched_by_mpi()) {
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    initialised_ = true;
  }
#endif
  g_current = this;
}

ProcessGroup::~ProcessGroup() {
#ifdef RHEO2D_WITH_MPI
  if (initialised_) MPI_Finalize();
#endif
  if (g_current == this) g_current = nullptr;
}

void ProcessGroup::barrier() const {
#ifdef RHEO2D_WITH_MPI
  if (initialised_) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

bool ProcessGroup::any(bool failed) const {
#ifdef RHEO2D_WITH_MPI
  if (initialised_) {
    int mine = failed ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return all != 0;
  }
#endif
  return failed;
}

bool ProcessGroup::built_with_mpi() {
#ifdef RHEO2D_WITH_MPI
  return true;
#else
  return false;
#endif
}

const ProcessGroup& ProcessGroup::current() {
  static const ProcessGroup local{LocalTag{}};
  return g_current ? *g_current : local;
}

}  // namespace rheo2d
