// `rheo2d iterate`: Paper II's Iterative method over every point of a sweep
// file with an [iterate] table. Per point: the Couette reference (the scene
// without gravity) and the gravity flow (round 0, no force) from their own
// preparations; then rounds m = 1, 2, ... under the force profile F^m, each
// replica starting from its own final state of round m - 1; after each round
// the ensemble's psi_b profile against the Couette one gives F^{m+1}
// (forces/iterative_update.hpp). Every replica run of every round is a part
// file in "<output>.parts/<round>/", written atomically; the forces are
// recomputed from the parts, so a killed iteration resumes at its first
// missing part and ends with the same bits.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>

#include "commands.hpp"
#include "ensemble.hpp"
#include "exit_codes.hpp"
#include "iterate_store.hpp"
#include "output_check.hpp"
#include "progress.hpp"
#include "replica.hpp"
#include "replica_run.hpp"
#include "scene_reader.hpp"
#include "scheduler.hpp"
#include "sweep_store.hpp"

namespace rheo2d {

namespace {

namespace fs = std::filesystem;

std::atomic<int> g_iterate_signal{0};
TaskScheduler* g_iterate_scheduler = nullptr;
extern "C" void on_iterate_signal(int sig) {
  g_iterate_signal.store(sig);
  if (g_iterate_scheduler) g_iterate_scheduler->cancel();
}

constexpr int kCouette = -1;  // the round label of the reference

std::string round_label(int round) {
  if (round == kCouette) return "couette";
  char name[32];
  std::snprintf(name, sizeof name, "round-%03d", round);
  return name;
}

// The scene a round runs: the reference without gravity, round 0 as given,
// later rounds under the force profile with the rounds' strains.
Scene round_scene(const Scene& base, const IterationSpec& it, int round, const std::vector<double>& force) {
  Scene s = base;
  if (round == kCouette) {
    s.gravity = GravitySpec{};
    s.name += " (Couette reference)";
    return s;
  }
  if (round == 0) return s;
  s.restoring.kind = RestoringKind::profile;
  s.restoring.force_big = force;
  if (std::isfinite(it.round_total_strain)) s.sampling.total_strain = it.round_total_strain;
  if (std::isfinite(it.round_start_strain)) {
    s.sampling.start_strain = it.round_start_strain;
    s.sampling.auto_start = false;
  }
  // A round after the first starts from a flow that is already sheared
  // everywhere: its averaging waits out the change of force
  // (round_start_strain), not the start of the flow from rest.
  s.sampling.start_local_strain = 0.0;
  s.name += " (iterate " + std::to_string(round) + ")";
  return s;
}

struct RoundTask {
  SweepTask task;        // its seed and replica: the same in every round (start_from needs the same draw)
  SweepPoint point;      // the round's scene
  std::string part;      // where the run is saved
  std::string start;     // the part whose final state it starts from (empty: prepare)
};

std::string part_in(const std::string& parts, int round, const SweepTask& t) {
  const fs::path dir = fs::path(parts) / round_label(round);
  return part_path(dir.string(), t);
}

// Runs every task without a finished part; parts are written as tasks end.
// Returns false if interrupted by a signal.
bool run_round_tasks(const std::vector<RoundTask>& tasks, TaskScheduler& scheduler) {
  std::vector<RoundTask> todo;
  std::vector<double> cost;
  for (const auto& t : tasks) {
    if (part_is_done(t.part, t.task, t.point)) continue;
    const fs::path dir = fs::path(t.part).parent_path();
    fs::create_directories(dir);
    fs::remove(t.part);  // another program's or scene's: never read in its place
    for (const auto& e : fs::directory_iterator(dir))  // left by a killed writer
      if (e.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(e.path());
    todo.push_back(t);
    cost.push_back(estimated_particle_steps(t.point.scene));
  }
  if (todo.empty()) return true;
  spdlog::info("{} replica runs to do ({} already done)", todo.size(), tasks.size() - todo.size());
  const auto t0 = std::chrono::steady_clock::now();
  int finished = 0;
  scheduler.run(
      todo, cost,
      [&](const RoundTask& t, std::size_t) {
        const std::string log_path = t.part.substr(0, t.part.size() - 3) + ".log";
        std::ofstream log(log_path);
        RunHooks hooks;
        hooks.log = [&](const std::string& m) { log << utc_now() << " " << m << "\n" << std::flush; };
        hooks.on_sample = [](const Sample&, const Replica&) {
          if (const int sig = g_iterate_signal.load()) throw RunInterrupted{sig};
        };
        std::optional<ParticleState> start;
        if (!t.start.empty()) start = read_run(t.start).final_state;
        RunResult r = run_replica(t.point.scene, t.point.scene_toml, t.task.seed, hooks, nullptr,
                                  start ? &*start : nullptr);
        r.provenance.command_line = "replica " + std::to_string(t.task.replica) + " of " + t.point.scene.name;
        write_run(t.part, r);
        return r.provenance.status;
      },
      [&](std::size_t k, TaskOutcome<std::string>&& out) {
        const RoundTask& t = todo[k];
        if (out.status == TaskStatus::cancelled || (!out.ok() && g_iterate_signal.load())) return;
        ++finished;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!out.ok())
          spdlog::error("{}, replica {}: could not run: {}", t.point.scene.name, t.task.replica, out.error);
        else
          spdlog::info("[{}/{}] {}, replica {}: {} ({})", finished, todo.size(), t.point.scene.name,
                       t.task.replica, *out.result, format_duration(elapsed));
      });
  return g_iterate_signal.load() == 0;
}

struct Reduced {
  EnsembleProfiles profiles;
  std::vector<std::vector<double>> psi_big;  // per replica, in replica order
  int ok = 0;
  std::string failure;  // the first replica that did not complete
  ParticleState state;  // replica 0's final state (counts and masses)
};

Reduced reduce_round(const std::vector<RoundTask>& tasks) {
  Reduced out;
  ProfileEnsemble ens;
  for (const auto& t : tasks) {
    RunResult r;
    try {
      if (!part_is_done(t.part, t.task, t.point)) throw std::runtime_error("no finished run of this round's scene");
      r = read_run(t.part);
    } catch (const std::exception& e) {
      if (out.failure.empty()) out.failure = "replica " + std::to_string(t.task.replica) + ": " + e.what();
      ens.skip(static_cast<std::size_t>(t.task.replica));
      continue;
    }
    if (r.provenance.status != "complete" || r.profiles.n_samples == 0) {
      if (out.failure.empty())
        out.failure = "replica " + std::to_string(t.task.replica) + ": " +
                      (r.provenance.status != "complete" ? r.provenance.status : "no steady-state samples");
      ens.skip(static_cast<std::size_t>(t.task.replica));
      continue;
    }
    ProfileRecord rec;
    for (const auto& f : Profiles::fields()) rec[f.name] = r.profiles.*f.field;
    ens.add(static_cast<std::size_t>(t.task.replica), rec);
    out.psi_big.push_back(r.profiles.psi_big);
    if (out.ok == 0) out.state = r.final_state;
    ++out.ok;
  }
  for (const auto& n : ens.names()) out.profiles[n] = {ens.mean(n), ens.standard_error(n)};
  return out;
}

// The counts of the flowing species and a big disc's mass (rho = 1).
void species_of(const ParticleState& s, PointIteration& out) {
  out.n_big = out.n_small = 0;
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    if (s.group[i] != 0) continue;
    if (s.species[i]) {
      if (out.n_big == 0) out.m_big = std::numbers::pi * s.radius[i] * s.radius[i];
      out.n_big += 1;
    } else {
      out.n_small += 1;
    }
  }
}

struct PointState {
  PointIteration out;
  std::vector<double> force;  // the force of the round to run next
  std::vector<std::vector<double>> couette_psi;  // the reference's psi_b per replica
  BinRange bulk;              // the bulk bins, fixed by round 0 for every round
  int homogeneous_in_a_row = 0;
  bool active = true;
};

}  // namespace

int iterate_command(const SweepOptions& o) {
  Sweep sweep;
  try {
    sweep = read_sweep_file(o.sweep_path);
  } catch (const SceneValidationError& e) {
    std::cerr << e.what() << "\nnothing was run or written\n";
    return exit_code::bad_input;
  }
  if (!sweep.iterate) {
    std::cerr << o.sweep_path << ": no [iterate] table: `rheo2d iterate` runs the Iterative method of a sweep "
              << "file with one (docs/paper2.md); for a plain ensemble use `rheo2d sweep`\n";
    return exit_code::bad_input;
  }
  const IterationSpec& it = *sweep.iterate;
  if (o.dry_run) {
    // The table is the gravity flows'; the references and the rounds add to it.
    double references = 0, rounds = 0, flows = 0;
    for (const SweepTask& t : sweep.tasks) {
      const Scene& base = sweep.points[static_cast<std::size_t>(t.point)].scene;
      const std::vector<double> zero(static_cast<std::size_t>(profile_bins(base)), 0.0);
      flows += estimated_particle_steps(base);
      references += estimated_particle_steps(round_scene(base, it, kCouette, zero));
      rounds += it.max_rounds * estimated_particle_steps(round_scene(base, it, 1, zero));
    }
    std::cout << task_table(sweep) << std::flush;
    std::printf("the gravity flows above (round 0), %.3g particle-steps; their Couette references %.3g; up to %d "
                "rounds under a force %.3g (each estimate counts a preparation those rounds do not have); at most "
                "%.3g in all, about %.3g core-seconds at the reference rate\n",
                flows, references, it.max_rounds, rounds, flows + references + rounds,
                (flows + references + rounds) /
                    reference_particle_steps_per_core_second(sweep.points.front().scene));
    return exit_code::done;
  }
  const std::string parts = parts_directory(o.output_path);
  try {
    check_writable(o.output_path);
    prepare_parts_directory(parts, sweep, o.resume);
  } catch (const std::exception& e) {
    std::cerr << "rheo2d iterate: " << e.what() << "\n";
    return exit_code::bad_input;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  TaskScheduler scheduler(o.threads);
  g_iterate_signal.store(0);
  g_iterate_scheduler = &scheduler;
  std::signal(SIGINT, on_iterate_signal);
  std::signal(SIGTERM, on_iterate_signal);
  auto restore_signals = [] {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    g_iterate_scheduler = nullptr;
  };
  auto interrupted = [&] {
    restore_signals();
    spdlog::warn("signal {}: stopped; `rheo2d iterate {} -o {} --resume` continues from the finished replica runs",
                 g_iterate_signal.load(), o.sweep_path, o.output_path);
    return exit_code::interrupted(g_iterate_signal.load());
  };

  std::vector<PointState> states(sweep.points.size());
  auto tasks_of = [&](std::size_t p, int round) {
    const SweepPoint& base = sweep.points[p];
    SweepPoint pt = base;
    pt.scene = round_scene(base.scene, it, round, states[p].force);
    pt.scene_toml = scene_to_toml(pt.scene);
    std::vector<RoundTask> v;
    for (const SweepTask& t : sweep.tasks) {
      if (t.point != base.index) continue;
      v.push_back({t, pt, part_in(parts, round, t), round >= 1 ? part_in(parts, round - 1, t) : std::string()});
    }
    return v;
  };

  // The references and the gravity flows, all at once.
  {
    std::vector<RoundTask> first;
    for (std::size_t p = 0; p < sweep.points.size(); ++p) {
      states[p].out.point = sweep.points[p].index;
      states[p].out.parameters = sweep.points[p].parameters;
      states[p].force.assign(static_cast<std::size_t>(profile_bins(sweep.points[p].scene)), 0.0);
      for (int round : {kCouette, 0})
        for (auto& t : tasks_of(p, round)) first.push_back(std::move(t));
    }
    spdlog::info("iterate {}: {} points x {} replicas; Couette references and gravity flows", sweep.name,
                 sweep.points.size(), sweep.replicas);
    if (!run_round_tasks(first, scheduler)) return interrupted();
    for (std::size_t p = 0; p < sweep.points.size(); ++p) {
      const Reduced c = reduce_round(tasks_of(p, kCouette));
      states[p].out.couette = c.profiles;
      states[p].out.couette_replicas = c.ok;
      states[p].couette_psi = c.psi_big;
      if (!c.failure.empty()) {
        states[p].out.status = "failed: Couette reference, " + c.failure;
        states[p].active = false;
      }
    }
  }

  for (int round = 0;; ++round) {
    std::vector<RoundTask> next;
    for (std::size_t p = 0; p < sweep.points.size(); ++p) {
      PointState& st = states[p];
      if (!st.active) continue;
      const Reduced r = reduce_round(tasks_of(p, round));
      if (!r.failure.empty()) {
        st.out.status = "failed: round " + std::to_string(round) + ", " + r.failure;
        st.active = false;
        continue;
      }
      PointIteration& out = st.out;
      const Scene& scene = sweep.points[p].scene;
      IterationInput in;
      in.y = r.profiles.at("y").first;
      if (round == 0) {
        species_of(r.state, out);
        // The bulk's bins once, from the gravity flow's mean gap: a bin that
        // left the bulk later would keep a force no round updates.
        const double width = in.y.size() > 1 ? in.y[1] - in.y[0] : 2 * in.y[0];
        const double gap = in.y.back() + 0.5 * width;
        st.bulk = bins_within(in.y, scene.sampling.wall_margin, gap - scene.sampling.wall_margin);
      }
      in.bulk = st.bulk;
      // Replica r against replica r of the reference (the same seed): every
      // replica of both completed (a failure above ends the point).
      for (std::size_t k = 0; k < r.psi_big.size() && k < st.couette_psi.size(); ++k) {
        std::vector<double> d(r.psi_big[k].size());
        for (std::size_t b = 0; b < d.size() && b < st.couette_psi[k].size(); ++b)
          d[b] = r.psi_big[k][b] - st.couette_psi[k][b];
        in.deviation_by_replica.push_back(std::move(d));
      }
      in.force_big = st.force;
      in.kappa = it.kappa;
      in.n_big = out.n_big;
      in.n_small = out.n_small;
      in.half_width = it.half_width;
      IterationRound rec;
      rec.round = round;
      rec.replicas = r.ok;
      rec.profiles = r.profiles;
      rec.force_big = st.force;
      try {
        rec.update = iterative_update(in);
      } catch (const std::exception& e) {
        out.status = "failed: round " + std::to_string(round) + ", " + e.what();
        st.active = false;
        continue;
      }
      const double chi2 = rec.update.chi2_per_bin;
      if (round >= 1) st.homogeneous_in_a_row = chi2 <= it.chi2_target ? st.homogeneous_in_a_row + 1 : 0;
      spdlog::info("point {} round {}: chi2 per bulk bin {:.3g} (target {:.3g}; {} in a row), max |psi_b - psi_b^C| "
                   "{:.3g}",
                   out.point, round, chi2, it.chi2_target, st.homogeneous_in_a_row, rec.update.max_abs_deviation);
      out.y = in.y;
      out.bulk_first = static_cast<int>(in.bulk.first);
      out.bulk_last = static_cast<int>(in.bulk.last);
      const std::vector<double> applied = st.force;
      // The final force is the one the last round ran under; its errors are
      // the next update's own noise and the last change.
      out.force_big = applied;
      out.force_small.resize(applied.size());
      out.force_big_stat_error = rec.update.force_step_error;
      out.force_big_change.assign(applied.size(), 0.0);
      if (out.rounds.size() >= 1)
        for (std::size_t k = 0; k < applied.size(); ++k)
          out.force_big_change[k] = std::abs(applied[k] - out.rounds.back().force_big[k]);
      out.force_big_error.resize(applied.size());
      out.g0 = 4.0 * scene.gravity.g_star / std::numbers::pi;  // P = 1, rho = 1
      out.force_big_reduced.resize(applied.size());
      out.force_big_reduced_error.resize(applied.size());
      for (std::size_t k = 0; k < applied.size(); ++k) {
        out.force_small[k] = -applied[k] * out.n_big / out.n_small;
        out.force_big_error[k] = std::hypot(out.force_big_stat_error[k], out.force_big_change[k]);
        out.force_big_reduced[k] = applied[k] / (out.m_big * out.g0);
        out.force_big_reduced_error[k] = out.force_big_error[k] / (out.m_big * out.g0);
      }
      st.force = rec.update.force_big;
      out.rounds.push_back(std::move(rec));
      if (st.homogeneous_in_a_row >= it.rounds_below) {
        out.status = "converged after " + std::to_string(round) + " rounds";
        out.converged = true;
        st.active = false;
      } else if (round >= it.max_rounds) {
        out.status = "not converged after " + std::to_string(round) + " rounds (max_rounds): the final force is the "
                     "last round's";
        st.active = false;
      } else {
        for (auto& t : tasks_of(p, round + 1)) next.push_back(std::move(t));
      }
    }
    if (next.empty()) break;
    spdlog::info("iterate {}: round {}", sweep.name, round + 1);
    if (!run_round_tasks(next, scheduler)) return interrupted();
  }
  restore_signals();

  std::vector<PointIteration> results;
  int failed = 0;
  for (auto& st : states) {
    if (st.out.status.starts_with("failed")) ++failed;
    spdlog::info("point {}: {}", st.out.point, st.out.status);
    results.push_back(std::move(st.out));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const SweepProvenance prov{o.command_line, started, utc_now(), host_name(), o.threads, 1, wall};
  try {
    write_iteration(o.output_path, sweep, results, prov);
  } catch (const std::exception& e) {
    spdlog::error("could not write {}: {}", o.output_path, e.what());
    return exit_code::write_failed;
  }
  spdlog::info("wrote {} ({} points, {} failed) in {}", o.output_path, results.size(), failed, format_duration(wall));
  return failed ? exit_code::replicas_failed : exit_code::done;
}

}  // namespace rheo2d
