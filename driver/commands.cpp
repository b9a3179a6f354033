#include "commands.hpp"

#include <hdf5.h>
#include <spdlog/spdlog.h>
#include <tbb/version.h>
#include <unistd.h>

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "exit_codes.hpp"
#include "output_check.hpp"
#include "process_group.hpp"
#include "progress.hpp"
#include "replica_run.hpp"
#include "run_store.hpp"
#include "scene_reader.hpp"
#include "version.hpp"

namespace rheo2d {

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

}  // namespace

std::string version_text() {
  std::ostringstream s;
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  s << "rheo2d " << build::version << " (commit " << build::git_commit << ", " << build::build_type
    << ")\n"
    << "features: discs, inertial dynamics, spring-dashpot + Coulomb friction, rough walls, "
       "gravity none/constant/linear\n"
    << "libraries: oneTBB " << TBB_VERSION_MAJOR << "." << TBB_VERSION_MINOR << ", Eigen "
    << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << ", HDF5 "
    << maj << "." << min << "." << rel << "\n"
    << "MPI: " << (ProcessGroup::built_with_mpi() ? "built in (mpirun -n K rheo2d sweep ...)" : "not built in")
    << "\n"
    << "sanitizers: " << (std::string(build::sanitizers).empty() ? "none" : build::sanitizers) << "\n";
  return s.str();
}

int validate_command(const std::string& scene_path) {
  try {
    const Scene scene = read_scene_file(scene_path);
    const Replica probe(scene, 1);
    std::cout << scene_path << ": ok (" << scene.cell.n_particles << " particles, dt = "
              << probe.time_step() << ", " << scene.sampling.total_strain << " strain)\n";
    return exit_code::done;
  } catch (const SceneValidationError& e) {
    std::cerr << e.what() << "\n";
    return exit_code::bad_input;
  }
}

int inspect_command(const std::string& path) {
  try {
    std::cout << describe_file(path);
    return exit_code::done;
  } catch (const std::exception& e) {
    std::cerr << "rheo2d inspect: " << e.what() << "\n";
    return exit_code::bad_input;
  }
}

int run_command(const RunOptions& options) {
  Scene scene;
  try {
    scene = read_scene_file(options.scene_path);
    check_writable(options.output_path);
  } catch (const SceneValidationError& e) {
    std::cerr << e.what() << "\n" << "nothing was run or written\n";
    return exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "rheo2d run: " << e.what() << "; nothing was run\n";
    return exit_code::bad_input;
  }

  g_signal.store(0);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  RunHooks hooks;
  hooks.log = [](const std::string& m) { spdlog::info("{}", m); };
  ProgressLine progress(scene.sampling.total_strain, options.progress_seconds);
  hooks.on_sample = [&](const Sample& s, const Replica& r) {
    progress.update(s.strain, r.counters().particle_steps);
    if (const int sig = g_signal.load()) throw RunInterrupted{sig};
  };
  RunResult result, partial;
  int code = exit_code::done;
  try {
    result = run_replica(scene, scene_to_toml(scene), options.seed, hooks, &partial);
    if (result.provenance.status != "complete") code = exit_code::replicas_failed;
  } catch (const RunInterrupted& i) {
    result = std::move(partial);
    spdlog::warn("signal {} received: writing what was computed ({})", i.signal,
                 result.provenance.status);
    code = exit_code::interrupted(i.signal);
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  auto& prov = result.provenance;
  prov.scene_file = options.scene_path;
  prov.command_line = options.command_line;
  try {
    write_run(options.output_path, result);
  } catch (const std::exception& e) {
    spdlog::error("could not write {}: {}", options.output_path, e.what());
    return exit_code::write_failed;
  }
  if (code == exit_code::done) {
    const std::pair<double, double> none{NAN, NAN};
    const auto mu = result.summary.count("mu") ? result.summary.at("mu") : none;
    const auto phi = result.summary.count("phi") ? result.summary.at("phi") : none;
    spdlog::info("done in {:.1f} s (shear {:.3g} particle-steps/s): mu = {:.4f} +- {:.4f}, phi = {:.4f} +- {:.4f}",
                 prov.wall_time_s, prov.shear_particle_steps / prov.shear_wall_time_s, mu.first, mu.second,
                 phi.first, phi.second);
  }
  spdlog::info("wrote {}", options.output_path);
  return code;
}

}  // namespace rheo2d
