#pragma once
// Scene files (TOML) to a validated Scene, and back. Every problem in a file —
// syntax, unknown keys, wrong types, values out of range, combinations the
// integrator cannot run — is collected and reported at once, before anything
// runs, with file:line:column and a suggestion where one can be made.
// The keys, types, defaults and ranges are listed in docs/scene-reference.md.
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "scene.hpp"

namespace rheo2d {

struct SceneError {
  std::string file;
  int line = 0;    // 1-based; 0 when there is no position (file unreadable, or
  int column = 0;  // the offending value is a default that is not in the file)
  std::string key;  // dotted, e.g. "contact.friction"; empty for syntax/file errors
  std::string message;  // self-contained: names the key and value itself

  // "file:line:col: key: message"; the position is left out when line is 0
  // and the key when it is empty.
  std::string to_string() const;
};

class SceneValidationError : public std::runtime_error {
 public:
  explicit SceneValidationError(std::vector<SceneError> errs);
  std::vector<SceneError> errors;  // in file order
};

// Throws SceneValidationError, also when the file cannot be read or is not
// valid TOML (then with toml++'s position of the syntax error).
Scene read_scene_file(const std::string& path);
Scene read_scene_string(std::string_view toml, const std::string& source_name = "<string>");

// The fully resolved scene: every key, defaults filled in, with a comment per
// key. read_scene_string(scene_to_toml(s)) == s exactly (doubles are written
// in their shortest round-trip form).
std::string scene_to_toml(const Scene& scene);

// Every key a scene file may hold, dotted ("contact.friction"), in file order.
std::vector<std::string> scene_keys();

// --- For files that embed or extend scenes (sweep files) -------------------

// A scene read from an already parsed TOML table, errors returned, not thrown.
struct SceneCheck {
  Scene scene;  // a key with an error keeps its default
  // Each key on its own: unknown keys and tables, types, ranges, choices.
  std::vector<SceneError> errors;
  // Keys that are each valid but cannot run together ("Checks across keys" in
  // docs/scene-reference.md); skipped for keys already in `errors`.
  std::vector<SceneError> combination_errors;
};
// The same checks and messages as read_scene_string. Each error is reported in
// the file its node was parsed from (the source path toml::parse records), so
// a table assembled from several parsed files — a base scene with a sweep's
// values moved into it (moving keeps a node's source; copying drops it) —
// names the file and position where the offending value was written. Errors
// on nodes without a source path, and on defaults, name `source_name`.
SceneCheck check_scene_table(const toml::table& root, const std::string& source_name);

// The scene reader's did-you-mean: the candidate nearest to `word` if it is a
// plausible typo (case-insensitive edit distance of at most a third of the
// word's length, 1 to 3 edits), else nothing.
std::optional<std::string> did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace rheo2d
