#pragma once
// Numbers and TOML values as text, for every message, table and file the
// driver writes: one function per job, so the same quantity reads the same
// in a validation error, a sweep's task table and `rheo2d inspect`.
#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace rheo2d {

// Shortest text that reads back to the same double, with the exponent written
// the way people write it (1e8, 1e-5; not 1e+08).
std::string pretty(double v);

// v to `digits` significant digits (printf's %g), for quantities shown for
// information: sig(v, 6) in `inspect`, sig(v, 3) in the task table.
std::string sig(double v, int digits);

// v rounded to `digits` significant digits towards the allowed side (down for
// an upper limit, up for a lower one), so a limit a message prints is one the
// user can paste back and still be inside it.
std::string floor_digits(double v, int digits);
std::string ceil_digits(double v, int digits);

// A TOML float literal: pretty(v), with ".0" added to an integral value so it
// does not read back as an integer.
std::string toml_float(double v);

// A TOML basic string: quoted, with quotes, backslashes and control
// characters escaped.
std::string toml_string(std::string_view s);

// A value as a TOML literal, as scene_to_toml writes it: integers in decimal,
// floats in shortest round-trip form with a decimal point or exponent (1.0,
// 0.01, 1e8), strings quoted and escaped, booleans; anything else described
// ("an array", "a table").
std::string toml_literal(const toml::node& value);

// What the user wrote, for messages: the type and the value ("integer 2",
// "float 0.4", "string \"x\"" (the first 40 characters, then "..."),
// "boolean true", "an array", "a table").
std::string describe(const toml::node& value);

}  // namespace rheo2d
