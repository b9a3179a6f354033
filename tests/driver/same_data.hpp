#pragma once
// Two results files hold the same data: every dataset's raw bytes equal,
// keyed by path, outside the provenance groups (wall times, hosts and
// command lines differ between runs by design).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "h5/h5_handle.hpp"

namespace rheo2d::test {

// Every dataset's raw bytes, keyed by path, skipping provenance (wall times,
// hosts, command lines differ between runs by design).
inline void collect(hid_t group, const std::string& prefix, std::map<std::string, std::vector<char>>& out) {
  for (const auto& link : h5::list_links(group)) {
    const std::string path = prefix + "/" + link.name;
    if (link.name == "provenance") continue;
    if (link.type == H5O_TYPE_GROUP) {
      h5::Group g = h5::open_group(group, link.name);
      collect(g, path, out);
    } else if (link.type == H5O_TYPE_DATASET) {
      h5::Dataset d = h5::open_dataset(group, link.name);
      const hid_t type = H5Dget_type(d);
      const hid_t native = H5Tget_native_type(type, H5T_DIR_DEFAULT);
      const hid_t space = H5Dget_space(d);
      const hssize_t n = H5Sget_simple_extent_npoints(space);
      std::vector<char> bytes;
      if (H5Tis_variable_str(type) > 0) {
        bytes.assign(path.begin(), path.end());  // strings: compared through their text below
        std::vector<char*> strs(n);
        H5Dread(d, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, strs.data());
        for (auto* s : strs) bytes.insert(bytes.end(), s, s + std::strlen(s));
        H5Dvlen_reclaim(native, space, H5P_DEFAULT, strs.data());
      } else {
        bytes.resize(static_cast<std::size_t>(n) * H5Tget_size(native));
        H5Dread(d, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
      }
      H5Sclose(space);
      H5Tclose(native);
      H5Tclose(type);
      out[path] = std::move(bytes);
    }
  }
}

inline std::map<std::string, std::vector<char>> data_of(const std::filesystem::path& file) {
  h5::QuietErrors quiet;
  h5::File f = h5::open_file_read(file.string());
  std::map<std::string, std::vector<char>> out;
  h5::Group root = h5::open_group(f, "/");
  collect(root, "", out);
  return out;
}

inline void expect_same_data(const std::filesystem::path& a, const std::filesystem::path& b,
                             std::size_t at_least = 100) {
  const auto da = data_of(a), db = data_of(b);
  ASSERT_EQ(da.size(), db.size());
  ASSERT_GT(da.size(), at_least);
  for (const auto& [path, bytes] : da) {
    ASSERT_TRUE(db.count(path)) << path;
    EXPECT_TRUE(bytes == db.at(path)) << path << " differs";
  }
}

}  // namespace rheo2d::test
