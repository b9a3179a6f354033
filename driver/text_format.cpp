#include "text_format.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace rheo2d {

std::string pretty(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::string mant = s.substr(0, e), exp = s.substr(e + 1);
    bool neg = false;
    if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) {
      neg = exp[0] == '-';
      exp.erase(0, 1);
    }
    exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
    s = mant + "e" + (neg ? "-" : "") + exp;
  }
  return s;
}

std::string sig(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

namespace {
std::string round_digits(double v, int digits, bool up) {
  if (!(v > 0) || !std::isfinite(v)) return pretty(v);
  const int e = static_cast<int>(std::floor(std::log10(v)));
  const double scale = std::pow(10.0, digits - 1 - e);
  double k = up ? std::ceil(v * scale) : std::floor(v * scale);
  // v * scale and k / scale each round; step once more if that crossed v.
  if (up && k / scale < v) k += 1;
  if (!up && k / scale > v) k -= 1;
  return sig(k / scale, digits);
}
}  // namespace

std::string floor_digits(double v, int digits) { return round_digits(v, digits, false); }
std::string ceil_digits(double v, int digits) { return round_digits(v, digits, true); }

std::string toml_float(double v) {
  std::string s = pretty(v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string toml_literal(const toml::node& value) {
  switch (value.type()) {
    case toml::node_type::string: return toml_string(value.as_string()->get());
    case toml::node_type::integer: return std::to_string(value.as_integer()->get());
    case toml::node_type::floating_point: return toml_float(value.as_floating_point()->get());
    case toml::node_type::boolean: return value.as_boolean()->get() ? "true" : "false";
    case toml::node_type::array: {
      std::string out = "[";
      const toml::array& a = *value.as_array();
      for (std::size_t k = 0; k < a.size(); ++k) out += (k ? ", " : "") + toml_literal(*a.get(k));
      return out + "]";
    }
    default: return describe(value);
  }
}

std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: {
      std::string_view s = n.as_string()->get();
      std::string shown = toml_string(s.size() > 40 ? s.substr(0, 40) : s);
      if (s.size() > 40) shown.insert(shown.size() - 1, "...");
      return "string " + shown;
    }
    case toml::node_type::integer: return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point: return "float " + toml_float(n.as_floating_point()->get());
    case toml::node_type::boolean: return n.as_boolean()->get() ? "boolean true" : "boolean false";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

}  // namespace rheo2d
