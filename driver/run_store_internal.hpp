#pragma once
// What the three parts of the run store (run_store_write.cpp,
// run_store_read.cpp, run_store_describe.cpp) share: the provenance fields,
// dataset names, and how a results file is opened and told apart from other
// files. Private to driver/; the interface is run_store.hpp.
#include <hdf5.h>

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "h5/h5_handle.hpp"
#include "run_store.hpp"

namespace rheo2d::run_store_detail {

namespace fs = std::filesystem;

struct StringField {
  const char* name;
  std::string Provenance::*field;
};
// scene_toml is not here: it is stored as a dataset because it can be larger
// than HDF5 likes attributes to be.
inline const std::vector<StringField>& provenance_strings() {
  static const std::vector<StringField> fields = {
      {"program_version", &Provenance::program_version},
      {"git_commit", &Provenance::git_commit},
      {"host", &Provenance::host},
      {"scene_file", &Provenance::scene_file},
      {"command_line", &Provenance::command_line},
      {"started_utc", &Provenance::started_utc},
      {"finished_utc", &Provenance::finished_utc},
      {"status", &Provenance::status},
  };
  return fields;
}

constexpr const char* kPdfName = "orientation_pdf";

template <class T>
std::span<const T> view(const std::vector<T>& v) {
  return {v.data(), v.size()};
}

inline std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

enum class FileKind { run, other_rheo2d, foreign };

struct Opened {
  h5::File file;
  FileKind kind = FileKind::foreign;
  std::string format;
  int version = 0;
};

// Tells missing, non-HDF5, damaged, foreign and rheo2d files apart, each with
// a message a user can act on.
Opened open_results(const std::string& path);

}  // namespace rheo2d::run_store_detail
