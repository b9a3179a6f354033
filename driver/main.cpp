// rheo2d: command-line entry point. Subcommands live in driver/commands.cpp;
// this file only wires CLI11 to them.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "exit_codes.hpp"
#include "process_group.hpp"

int main(int argc, char** argv) {
  // MPI (when built in and launched by mpirun) before anything else.
  rheo2d::ProcessGroup processes(&argc, &argv);
  CLI::App app{"rheo2d: 2D DEM of dense granular flows and suspensions in sheared cells"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  std::string log_level = "info";
  app.add_flag("--version", show_version, "print version, git commit and built-in features");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));

  rheo2d::RunOptions run;
  auto* run_cmd = app.add_subcommand("run", "prepare and shear one replica of a scene");
  run_cmd->add_option("scene", run.scene_path, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("-o,--output", run.output_path, "results file (HDF5)")->required();
  run_cmd->add_option("--seed", run.seed, "random seed of the replica");
  run_cmd->add_option("--progress-every", run.progress_seconds, "seconds between progress lines");

  rheo2d::SweepOptions sweep;
  sweep.threads = static_cast<int>(std::thread::hardware_concurrency());
  std::string shard;
  auto* sweep_cmd = app.add_subcommand("sweep", "run an ensemble: every point x replica of a sweep file");
  sweep_cmd->add_option("sweep", sweep.sweep_path, "sweep file (TOML)")->required()->check(CLI::ExistingFile);
  sweep_cmd->add_option("-o,--output", sweep.output_path, "results file (HDF5); required unless --dry-run");
  sweep_cmd->add_option("-j,--threads", sweep.threads, "worker threads")->check(CLI::PositiveNumber);
  sweep_cmd->add_flag("--resume", sweep.resume, "continue an interrupted sweep; finished tasks are not rerun");
  sweep_cmd->add_flag("--dry-run", sweep.dry_run, "print the task table and estimated cost, run nothing");
  sweep_cmd->add_option("--shard", shard, "i/K: run only tasks with index % K == i (then `rheo2d merge`)");

  rheo2d::SweepOptions iterate = sweep;
  auto* iterate_cmd =
      app.add_subcommand("iterate", "the Iterative method: rounds of each point's ensemble under the force they find");
  iterate_cmd->add_option("sweep", iterate.sweep_path, "sweep file (TOML) with an [iterate] table")
      ->required()
      ->check(CLI::ExistingFile);
  iterate_cmd->add_option("-o,--output", iterate.output_path, "results file (HDF5); required unless --dry-run");
  iterate_cmd->add_option("-j,--threads", iterate.threads, "worker threads")->check(CLI::PositiveNumber);
  iterate_cmd->add_flag("--resume", iterate.resume, "continue an interrupted iteration from its finished runs");
  iterate_cmd->add_flag("--dry-run", iterate.dry_run, "print the task table and estimated cost, run nothing");

  std::string merge_sweep, merge_output;
  auto* merge_cmd = app.add_subcommand("merge", "assemble the results of a sharded sweep");
  merge_cmd->add_option("sweep", merge_sweep, "sweep file (TOML)")->required()->check(CLI::ExistingFile);
  merge_cmd->add_option("-o,--output", merge_output, "results file (HDF5) the shards wrote parts for")->required();

  std::string validate_path;
  auto* validate_cmd = app.add_subcommand("validate", "check a scene file without running it");
  validate_cmd->add_option("scene", validate_path, "scene file (TOML)")->required();

  std::string inspect_path;
  auto* inspect_cmd = app.add_subcommand("inspect", "describe what a results file holds");
  inspect_cmd->add_option("file", inspect_path, "results file (HDF5)")->required();

  // CLI11's own exit codes (105 for a missing file, 106 for a bad option, ...)
  // would each be one more status to branch on: every parse error is bad
  // input, reported by CLI11's message; --help still exits 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return rheo2d::exit_code::bad_input;
  }
  for (int i = 0; i < argc; ++i) run.command_line += (i ? " " : "") + std::string(argv[i]);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern(processes.distributed()
                          ? "[%H:%M:%S] [rank " + std::to_string(processes.rank()) + "] [%^%l%$] %v"
                          : std::string("[%H:%M:%S] [%^%l%$] %v"));

  if (show_version) {
    std::cout << rheo2d::version_text();
    return rheo2d::exit_code::done;
  }
  if (*run_cmd) return rheo2d::run_command(run);
  if (*sweep_cmd) {
    sweep.command_line = run.command_line;
    if (!shard.empty()) {
      const auto slash = shard.find('/');
      try {
        if (slash == std::string::npos) throw std::invalid_argument(shard);
        sweep.shard_index = std::stoi(shard.substr(0, slash));
        sweep.shard_count = std::stoi(shard.substr(slash + 1));
      } catch (const std::exception&) {
        std::cerr << "rheo2d sweep: --shard takes i/K (e.g. 0/4), not '" << shard << "'\n";
        return rheo2d::exit_code::bad_input;
      }
    }
    if (sweep.output_path.empty() && !sweep.dry_run) {
      std::cerr << "rheo2d sweep: --output is required (unless --dry-run)\n";
      return rheo2d::exit_code::bad_input;
    }
    return rheo2d::sweep_command(sweep);
  }
  if (*iterate_cmd) {
    iterate.command_line = run.command_line;
    if (iterate.output_path.empty() && !iterate.dry_run) {
      std::cerr << "rheo2d iterate: --output is required (unless --dry-run)\n";
      return rheo2d::exit_code::bad_input;
    }
    return rheo2d::iterate_command(iterate);
  }
  if (*merge_cmd) return rheo2d::merge_command(merge_sweep, merge_output, run.command_line);
  if (*validate_cmd) return rheo2d::validate_command(validate_path);
  if (*inspect_cmd) return rheo2d::inspect_command(inspect_path);
  std::cout << app.help();
  return rheo2d::exit_code::done;
}
