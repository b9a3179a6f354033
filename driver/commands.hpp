#pragma once
// The program's subcommands, callable from main and from tests.
#include <cstdint>
#include <string>

namespace rheo2d {

struct RunOptions {
  std::string scene_path, output_path;
  std::uint64_t seed = 1;
  double progress_seconds = 10.0;
  std::string command_line;  // recorded in the results file
};

struct SweepOptions {
  std::string sweep_path, output_path;
  int threads = 1;
  bool resume = false, dry_run = false;
  int shard_index = 0, shard_count = 1;  // --shard i/K: run tasks with index % K == i
  std::string command_line;
};

std::string version_text();
int sweep_command(const SweepOptions& options);
// The Iterative method of a sweep file with an [iterate] table (driver/iterate_command.cpp).
int iterate_command(const SweepOptions& options);
int merge_command(const std::string& sweep_path, const std::string& output_path,
                  const std::string& command_line);
int run_command(const RunOptions& options);
int validate_command(const std::string& scene_path);
int inspect_command(const std::string& path);

}  // namespace rheo2d
