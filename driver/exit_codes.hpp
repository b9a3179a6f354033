#pragma once
// The exit status of every rheo2d command (docs/commands.md): scripts and
// batch systems branch on these, so each has one meaning.
namespace rheo2d::exit_code {

inline constexpr int done = 0;              // everything asked for was computed and written
inline constexpr int bad_input = 2;         // the command line, a scene or sweep file, or an input file is wrong: nothing ran
inline constexpr int replicas_failed = 3;   // written, but some replica failed (health checks) or did not complete
inline constexpr int write_failed = 4;      // computed, but the results file could not be written
inline constexpr int interrupted(int signal) { return 128 + signal; }  // SIGINT/SIGTERM: what was computed is kept

}  // namespace rheo2d::exit_code
