// `rheo2d sweep` and `rheo2d merge`: an ensemble of replica runs over the
// points of a sweep file, scheduled across threads (and shards/processes),
// each finished task saved as a part file so a killed sweep resumes where it
// stopped, and the parts assembled into one results file.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>

#include "commands.hpp"
#include "exit_codes.hpp"
#include "output_check.hpp"
#include "process_group.hpp"
#include "progress.hpp"
#include "replica_run.hpp"
#include "scheduler.hpp"
#include "sweep_store.hpp"

namespace rheo2d {

namespace {

std::atomic<int> g_sweep_signal{0};
TaskScheduler* g_scheduler = nullptr;
extern "C" void on_sweep_signal(int sig) {
  g_sweep_signal.store(sig);
  if (g_scheduler) g_scheduler->cancel();
}

struct TaskRecord {
  std::string status;
  std::int64_t particle_steps = 0;
  double mu = NAN, phi = NAN;
  bool drifting = false;  // its steady window failed the drift test (summary window_stationary = 0)
};

// One task: run the replica, log to its own file, save the part atomically.
TaskRecord run_task(const Sweep& sweep, const SweepTask& t, const std::string& parts_dir) {
  const SweepPoint& pt = sweep.points[t.point];
  const std::string part = part_path(parts_dir, t);
  std::ofstream log(part.substr(0, part.size() - 3) + ".log");
  RunHooks hooks;
  hooks.log = [&](const std::string& m) { log << utc_now() << " " << m << "\n" << std::flush; };
  hooks.on_sample = [](const Sample&, const Replica&) {
    if (const int sig = g_sweep_signal.load()) throw RunInterrupted{sig};
  };
  RunResult r = run_replica(pt.scene, pt.scene_toml, t.seed, hooks);
  r.provenance.scene_file = sweep.source_file;
  r.provenance.command_line = "task " + std::to_string(t.index) + " of sweep " + sweep.name;
  write_run(part, r);
  TaskRecord rec{r.provenance.status, r.provenance.particle_steps};
  if (r.summary.count("mu")) rec.mu = r.summary.at("mu").first;
  if (r.summary.count("phi")) rec.phi = r.summary.at("phi").first;
  if (const auto w = r.summary.find("window_stationary"); w != r.summary.end()) rec.drifting = w->second.first == 0;
  return rec;
}

std::string describe_point(const SweepPoint& pt) {
  std::string s;
  for (const auto& [k, v] : pt.parameters) s += (s.empty() ? "" : ", ") + k + " = " + v;
  return s.empty() ? "base scene" : s;
}

}  // namespace

int run_sweep_tasks(const Sweep& sweep, const SweepOptions& o, const ProcessGroup& group);

int sweep_command(const SweepOptions& o) {
  Sweep sweep;
  try {
    sweep = read_sweep_file(o.sweep_path);
  } catch (const SceneValidationError& e) {
    std::cerr << e.what() << "\nnothing was run or written\n";
    return exit_code::bad_input;
  }
  if (sweep.iterate) {
    std::cerr << o.sweep_path << ": the file has an [iterate] table: run it with `rheo2d iterate`, which runs its "
              << "rounds in order (a sweep would run each point once)\n";
    return exit_code::bad_input;
  }
  const ProcessGroup& group = ProcessGroup::current();
  if (o.dry_run) {
    if (group.rank() == 0) std::cout << task_table(sweep);
    return exit_code::done;
  }
  // Under MPI each rank takes the tasks of its own shard; the parts directory
  // is shared (one file system), rank 0 creates it and assembles the result.
  SweepOptions mine = o;
  if (group.distributed()) {
    if (o.shard_count > 1) {
      std::cerr << "rheo2d sweep: --shard and mpirun both split the tasks; use one of them\n";
      return exit_code::bad_input;
    }
    mine.shard_index = group.rank();
    mine.shard_count = group.size();
  }
  return run_sweep_tasks(sweep, mine, group);
}

int run_sweep_tasks(const Sweep& sweep, const SweepOptions& o, const ProcessGroup& group) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    std::cerr << "rheo2d sweep: --shard " << o.shard_index << "/" << o.shard_count
              << " is not i/K with 0 <= i < K\n";
    return exit_code::bad_input;
  }
  const std::string parts = parts_directory(o.output_path);
  bool setup_failed = false;
  if (group.rank() == 0) {
    try {
      check_writable(o.output_path);
      prepare_parts_directory(parts, sweep, o.resume);
    } catch (const std::exception& e) {
      std::cerr << "rheo2d sweep: " << e.what() << "\n";
      setup_failed = true;
    }
  }
  if (group.any(setup_failed)) return exit_code::bad_input;

  // This shard's tasks that have no finished part yet.
  std::vector<SweepTask> todo;
  std::vector<double> cost;
  int already = 0;
  for (const auto& t : sweep.tasks) {
    if (t.index % o.shard_count != o.shard_index) continue;
    if (part_is_done(part_path(parts, t), t, sweep.points[t.point])) {
      ++already;
      continue;
    }
    todo.push_back(t);
    cost.push_back(estimated_particle_steps(sweep.points[t.point].scene));
  }
  double total_cost = 0;
  for (double c : cost) total_cost += c;
  spdlog::info("sweep {}: {} points x {} replicas = {} tasks; {} to run here ({} already done), "
               "~{:.3g} particle-steps on {} threads",
               sweep.name, sweep.points.size(), sweep.replicas, sweep.tasks.size(), todo.size(),
               already, total_cost, o.threads);

  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  TaskScheduler scheduler(o.threads);
  g_sweep_signal.store(0);
  g_scheduler = &scheduler;
  std::signal(SIGINT, on_sweep_signal);
  std::signal(SIGTERM, on_sweep_signal);
  int done = 0, failed = 0, interrupted = 0;
  double done_cost = 0;
  std::int64_t steps = 0;
  scheduler.run(
      todo, cost, [&](const SweepTask& t, std::size_t) { return run_task(sweep, t, parts); },
      [&](std::size_t k, TaskOutcome<TaskRecord>&& out) {
        const SweepTask& t = todo[k];
        const std::string where = "task " + std::to_string(t.index) + " (point " +
                                  std::to_string(t.point) + ": " + describe_point(sweep.points[t.point]) +
                                  ", replica " + std::to_string(t.replica) + ")";
        if (out.status == TaskStatus::cancelled || (!out.ok() && g_sweep_signal.load())) {
          ++interrupted;
          return;
        }
        if (!out.ok()) {
          ++failed;
          spdlog::error("{} could not run: {}", where, out.error);
          return;
        }
        steps += out.result->particle_steps;
        done_cost += cost[k];
        if (out.result->status == "complete") {
          ++done;
        } else {
          ++failed;
          spdlog::warn("{} {}", where, out.result->status);
        }
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double eta = done_cost > 0 ? elapsed * (total_cost - done_cost) / done_cost : 0.0;
        spdlog::info("[{}/{} done, {} failed] {}: mu = {:.4f}, phi = {:.4f}{}; {:.3g} particle-steps/s, ETA {}",
                     done + failed, todo.size(), failed, where, out.result->mu, out.result->phi,
                     out.result->drifting ? " (window not stationary: see its log)" : "", steps / elapsed,
                     format_duration(eta));
      });
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  g_scheduler = nullptr;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (const int sig = g_sweep_signal.load()) {
    spdlog::warn("signal {}: stopped with {} tasks finished and {} not; `rheo2d sweep {} -o {} --resume` "
                 "continues without repeating finished tasks",
                 sig, done + failed + already, interrupted, o.sweep_path, o.output_path);
    return exit_code::interrupted(sig);
  }
  if (group.distributed()) {
    // Every rank's parts are on disk before rank 0 assembles them.
    const bool any_failed = group.any(failed > 0);
    group.barrier();
    if (group.rank() != 0) return failed ? exit_code::replicas_failed : exit_code::done;
    failed = any_failed ? std::max(failed, 1) : failed;
  } else if (o.shard_count > 1) {
    spdlog::info("shard {}/{} finished; when every shard has, `rheo2d merge {} -o {}` assembles the results",
                 o.shard_index, o.shard_count, o.sweep_path, o.output_path);
    return failed ? exit_code::replicas_failed : exit_code::done;
  }
  SweepProvenance prov{o.command_line, started, utc_now(), host_name(), o.threads, group.size(), wall};
  try {
    assemble_sweep(o.output_path, sweep, parts, prov);
  } catch (const std::exception& e) {
    spdlog::error("could not assemble {}: {}", o.output_path, e.what());
    return exit_code::write_failed;
  }
  spdlog::info("wrote {} ({} tasks, {} failed) in {}", o.output_path, sweep.tasks.size(), failed,
               format_duration(wall));
  return failed ? exit_code::replicas_failed : exit_code::done;
}

int merge_command(const std::string& sweep_path, const std::string& output_path,
                  const std::string& command_line) {
  Sweep sweep;
  try {
    sweep = read_sweep_file(sweep_path);
    const std::string parts = parts_directory(output_path);
    prepare_parts_directory(parts, sweep, true);
    SweepProvenance prov{command_line, "", utc_now(), host_name(), 0, 0, 0};
    assemble_sweep(output_path, sweep, parts, prov);
  } catch (const SceneValidationError& e) {
    std::cerr << e.what() << "\n";
    return exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "rheo2d merge: " << e.what() << "\n";
    return exit_code::bad_input;
  }
  spdlog::info("wrote {}", output_path);
  return exit_code::done;
}

}  // namespace rheo2d
