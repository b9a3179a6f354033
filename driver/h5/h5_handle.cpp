#include "h5/h5_handle.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <type_traits>

namespace rheo2d::h5 {
namespace {

// Above this many elements a dataset is chunked and compressed; below it the
// filter overhead (and the chunk index) costs more than it saves.
constexpr hsize_t kChunkThreshold = 512;
// Elements per chunk: ~128 KiB of doubles, big enough for deflate to work well
// and small enough that reading a slice does not inflate the whole dataset.
constexpr hsize_t kChunkElements = 16384;
constexpr unsigned kDeflateLevel = 4;

herr_t collect_error(unsigned, const H5E_error2_t* e, void* data) {
  auto& parts = *static_cast<std::vector<std::string>*>(data);
  if (e->desc && *e->desc && (parts.empty() || parts.back() != e->desc)) parts.emplace_back(e->desc);
  return 0;
}

// Outermost call first, so the text reads as "what failed: because ...".
std::string error_stack_text() {
  std::vector<std::string> parts;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &parts);
  H5Eclear2(H5E_DEFAULT);
  std::string out;
  for (const auto& p : parts) {
    if (!out.empty()) out += ": ";
    out += p;
  }
  return out;
}

std::string file_name(hid_t loc) {
  ssize_t n = H5Fget_name(loc, nullptr, 0);
  if (n <= 0) return "?";
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  H5Fget_name(loc, s.data(), s.size());
  s.resize(static_cast<std::size_t>(n));
  return s;
}

std::string join_path(const std::string& base, const std::string& name) {
  if (name.empty()) return base;
  if (name.front() == '/') return name;
  if (base.empty() || base == "/") return "/" + name;
  return base + "/" + name;
}

[[noreturn]] void throw_with(const std::string& where, const std::string& what, const std::string& stack) {
  std::string msg = where + ": " + what;
  if (!stack.empty()) msg += ": " + stack;
  throw Error(msg);
}

[[noreturn]] void fail_attribute(hid_t obj, const std::string& name, const std::string& what) {
  std::string stack = error_stack_text();
  throw_with(file_name(obj) + ": " + object_path(obj) + " attribute '" + name + "'", what, stack);
}

void check(herr_t rc, hid_t loc, const std::string& name, const char* what) {
  if (rc < 0) fail(loc, name, what);
}

template <class T>
struct Traits;
template <>
struct Traits<double> {
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
  static constexpr H5T_class_t cls = H5T_FLOAT;
};
template <>
struct Traits<std::int32_t> {
  static hid_t mem() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
};
template <>
struct Traits<std::int64_t> {
  static hid_t mem() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
};
template <>
struct Traits<std::uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
};
template <>
struct Traits<std::uint32_t> {
  static hid_t mem() { return H5T_NATIVE_UINT32; }
  static hid_t file() { return H5T_STD_U32LE; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
};
template <>
struct Traits<std::uint64_t> {
  static hid_t mem() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
};

const char* class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return "floating-point";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    default: return "non-numeric";
  }
}

std::string type_name(hid_t type) {
  H5T_class_t c = H5Tget_class(type);
  std::size_t bits = 8 * H5Tget_size(type);
  if (c == H5T_FLOAT) return "float" + std::to_string(bits);
  if (c == H5T_INTEGER) return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
  if (c == H5T_STRING) return "string";
  return class_name(c);
}

Datatype vlen_utf8() {
  Datatype t(H5Tcopy(H5T_C_S1));
  if (!t || H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0)
    throw Error("cannot build the HDF5 string type: " + error_stack_text());
  return t;
}

hsize_t element_count(const std::vector<hsize_t>& dims) {
  return std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
}

Dataspace make_space(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims) {
  Dataspace s(dims.empty() ? H5Screate(H5S_SCALAR)
                           : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  if (!s) fail(loc, name, "cannot create dataspace");
  return s;
}

// Object creation properties shared by groups and datasets.
void common_object_props(hid_t plist, hid_t loc, const std::string& name) {
  check(H5Pset_attr_creation_order(plist, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), loc, name,
        "cannot set attribute order");
  check(H5Pset_obj_track_times(plist, false), loc, name, "cannot disable timestamps");
}

PropList dataset_props(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims) {
  PropList dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (!dcpl) fail(loc, name, "cannot create dataset properties");
  common_object_props(dcpl, loc, name);
  if (dims.empty() || element_count(dims) <= kChunkThreshold) return dcpl;
  // Halving the longest axis keeps chunks compact in every direction.
  std::vector<hsize_t> chunk = dims;
  while (element_count(chunk) > kChunkElements) {
    auto longest = std::max_element(chunk.begin(), chunk.end());
    *longest = (*longest + 1) / 2;
  }
  check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), loc, name, "cannot set chunking");
  check(H5Pset_shuffle(dcpl), loc, name, "cannot set shuffle filter");
  // Without zlib the data are still correct, only larger.
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0)
    check(H5Pset_deflate(dcpl, kDeflateLevel), loc, name, "cannot set deflate filter");
  // A checksum per chunk turns silent corruption into a read error.
  check(H5Pset_fletcher32(dcpl), loc, name, "cannot set checksum filter");
  return dcpl;
}

Dataset create_dataset(hid_t loc, const std::string& name, hid_t file_type, const std::vector<hsize_t>& dims) {
  Dataspace space = make_space(loc, name, dims);
  PropList dcpl = dataset_props(loc, name, dims);
  Dataset d(H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT));
  if (!d) fail(loc, name, "cannot create dataset");
  return d;
}

Attribute create_attribute(hid_t obj, const std::string& name, hid_t file_type, const std::vector<hsize_t>& dims) {
  htri_t there = H5Aexists(obj, name.c_str());
  if (there < 0) fail_attribute(obj, name, "cannot query");
  if (there > 0 && H5Adelete(obj, name.c_str()) < 0) fail_attribute(obj, name, "cannot replace");
  Dataspace space = make_space(obj, name, dims);
  Attribute a(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!a) fail_attribute(obj, name, "cannot create");
  return a;
}

Attribute open_attribute(hid_t obj, const std::string& name) {
  htri_t there = H5Aexists(obj, name.c_str());
  if (there < 0) fail_attribute(obj, name, "cannot query");
  if (there == 0) fail_attribute(obj, name, "is missing");
  Attribute a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  if (!a) fail_attribute(obj, name, "cannot open");
  return a;
}

// Reads every string of a dataset or attribute, variable- or fixed-length
// (files written by other tools often use fixed-length strings).
std::vector<std::string> read_string_values(hid_t obj, bool is_attribute, hid_t loc, const std::string& name) {
  auto fail_here = [&](const std::string& what) {
    if (is_attribute) fail_attribute(loc, name, what);
    fail(loc, name, what);
  };
  Datatype ftype(is_attribute ? H5Aget_type(obj) : H5Dget_type(obj));
  Dataspace space(is_attribute ? H5Aget_space(obj) : H5Dget_space(obj));
  if (!ftype || !space) fail_here("cannot query type");
  H5T_class_t cls = H5Tget_class(ftype);
  if (cls != H5T_STRING) fail_here(std::string("holds ") + class_name(cls) + " data, expected strings");
  hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) fail_here("cannot query size");
  std::vector<std::string> out(static_cast<std::size_t>(n));
  if (n == 0) return out;
  auto read = [&](hid_t mtype, void* buf) {
    herr_t rc = is_attribute ? H5Aread(obj, mtype, buf) : H5Dread(obj, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    if (rc < 0) fail_here("cannot read");
  };
  if (H5Tis_variable_str(ftype) > 0) {
    Datatype mtype(H5Tcopy(H5T_C_S1));
    H5Tset_size(mtype, H5T_VARIABLE);
    H5Tset_cset(mtype, H5Tget_cset(ftype));
    std::vector<char*> buf(out.size(), nullptr);
    read(mtype, buf.data());
    for (std::size_t i = 0; i < out.size(); ++i)
      if (buf[i]) out[i] = buf[i];
    H5Dvlen_reclaim(mtype, space, H5P_DEFAULT, buf.data());
  } else {
    std::size_t size = H5Tget_size(ftype);
    Datatype mtype(H5Tcopy(ftype));
    std::vector<char> buf(out.size() * size);
    read(mtype, buf.data());
    bool spaces = H5Tget_strpad(ftype) == H5T_STR_SPACEPAD;
    for (std::size_t i = 0; i < out.size(); ++i) {
      std::string s(buf.data() + i * size, size);
      s.resize(std::strlen(s.c_str()));
      if (spaces) s.erase(s.find_last_not_of(' ') + 1);
      out[i] = std::move(s);
    }
  }
  return out;
}

void write_string_values(hid_t obj, bool is_attribute, hid_t loc, const std::string& name,
                         const std::vector<std::string>& values, hid_t type) {
  std::vector<const char*> ptrs;
  ptrs.reserve(values.size());
  for (const auto& v : values) ptrs.push_back(v.c_str());
  if (ptrs.empty()) return;
  if (is_attribute) {
    if (H5Awrite(obj, type, ptrs.data()) < 0) fail_attribute(loc, name, "cannot write");
  } else if (H5Dwrite(obj, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) {
    fail(loc, name, "cannot write dataset");
  }
}

template <class T>
void expect_class(hid_t type, hid_t loc, const std::string& name, bool is_attribute) {
  H5T_class_t cls = H5Tget_class(type);
  if (cls == Traits<T>::cls) return;
  std::string what = std::string("holds ") + class_name(cls) + " data, expected " + class_name(Traits<T>::cls);
  if (is_attribute) fail_attribute(loc, name, what);
  fail(loc, name, what);
}

std::vector<hsize_t> extent(hid_t space) {
  int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? static_cast<std::size_t>(rank) : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

}  // namespace

[[noreturn]] void fail(hid_t loc, const std::string& name, const std::string& what) {
  std::string stack = error_stack_text();
  throw_with(file_name(loc) + ": " + join_path(object_path(loc), name), what, stack);
}

[[noreturn]] void fail_path(const std::string& file, const std::string& what) {
  std::string stack = error_stack_text();
  throw_with(file, what, stack);
}

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

std::string object_path(hid_t obj) {
  if (H5Iget_type(obj) == H5I_FILE) return "/";
  ssize_t n = H5Iget_name(obj, nullptr, 0);
  if (n <= 0) return "?";
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  H5Iget_name(obj, s.data(), s.size());
  s.resize(static_cast<std::size_t>(n));
  return s;
}

File create_file(const std::string& path) {
  PropList fcpl(H5Pcreate(H5P_FILE_CREATE));
  PropList fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (!fcpl || !fapl) fail_path(path, "cannot create file properties");
  if (H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0 ||
      H5Pset_attr_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) < 0 ||
      H5Pset_obj_track_times(fcpl, false) < 0 ||
      // (No H5Pset_istore_k, though the default chunk B-tree node costs ~2 KiB
      // of index per chunked dataset: a non-default K needs a superblock
      // extension, whose object header carries timestamps that no property
      // turns off, and then the same results no longer give the same bytes.)
      H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18) < 0 ||
      H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0 ||
      // Cluster file systems often lack flock(); locking is a courtesy here
      // because the file is private until it is renamed into place.
      H5Pset_file_locking(fapl, true, true) < 0)
    fail_path(path, "cannot set file properties");
  File f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, fapl));
  if (!f) fail_path(path, "cannot create HDF5 file");
  return f;
}

File open_file_read(const std::string& path) {
  PropList fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl || H5Pset_file_locking(fapl, true, true) < 0) fail_path(path, "cannot set file properties");
  File f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl));
  if (!f) fail_path(path, "cannot open HDF5 file");
  return f;
}

void close_file(File& f, const std::string& path) {
  if (!f) return;
  if (H5Fclose(f.take()) < 0) fail_path(path, "cannot close HDF5 file");
}

Group create_group(hid_t loc, const std::string& name) {
  PropList gcpl(H5Pcreate(H5P_GROUP_CREATE));
  if (!gcpl) fail(loc, name, "cannot create group properties");
  common_object_props(gcpl, loc, name);
  check(H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), loc, name,
        "cannot set link order");
  Group g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT));
  if (!g) fail(loc, name, "cannot create group");
  return g;
}

Group open_group(hid_t loc, const std::string& name) {
  if (!exists(loc, name)) throw_with(file_name(loc) + ": " + join_path(object_path(loc), name), "group is missing", "");
  Group g(H5Gopen2(loc, name.c_str(), H5P_DEFAULT));
  if (!g) fail(loc, name, "cannot open group");
  return g;
}

Dataset open_dataset(hid_t loc, const std::string& name) {
  if (!exists(loc, name))
    throw_with(file_name(loc) + ": " + join_path(object_path(loc), name), "dataset is missing", "");
  Dataset d(H5Dopen2(loc, name.c_str(), H5P_DEFAULT));
  if (!d) fail(loc, name, "cannot open dataset");
  return d;
}

bool exists(hid_t loc, const std::string& path) {
  // H5Lexists needs every intermediate link to exist, so walk the components.
  std::string prefix;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (end > start) {
      if (!prefix.empty()) prefix += '/';
      prefix.append(path, start, end - start);
      htri_t there = H5Lexists(loc, prefix.c_str(), H5P_DEFAULT);
      if (there < 0) fail(loc, prefix, "cannot look up");
      if (there == 0) return false;
    }
    start = end + 1;
  }
  return true;
}

bool has_attribute(hid_t obj, const std::string& name) {
  htri_t there = H5Aexists(obj, name.c_str());
  if (there < 0) fail_attribute(obj, name, "cannot query");
  return there > 0;
}

void hard_link(hid_t loc, const std::string& target, const std::string& link_name) {
  check(H5Lcreate_hard(loc, target.c_str(), loc, link_name.c_str(), H5P_DEFAULT, H5P_DEFAULT), loc, link_name,
        ("cannot link to " + target).c_str());
}

void hard_link(hid_t target_loc, const std::string& target, hid_t link_loc, const std::string& link_name) {
  check(H5Lcreate_hard(target_loc, target.c_str(), link_loc, link_name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        link_loc, link_name, ("cannot link to " + target).c_str());
}

template <class T>
Dataset write_dataset(hid_t loc, const std::string& name, std::span<const T> data, std::vector<hsize_t> dims) {
  if (dims.empty()) dims = {data.size()};
  if (element_count(dims) != data.size())
    throw_with(file_name(loc) + ": " + join_path(object_path(loc), name), "shape does not match the data", "");
  Dataset d = create_dataset(loc, name, Traits<T>::file(), dims);
  if (!data.empty() && H5Dwrite(d, Traits<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail(loc, name, "cannot write dataset");
  return d;
}

template <class T>
std::vector<T> read_dataset(hid_t loc, const std::string& name, std::vector<hsize_t>* dims) {
  Dataset d = open_dataset(loc, name);
  Datatype type(H5Dget_type(d));
  Dataspace space(H5Dget_space(d));
  if (!type || !space) fail(loc, name, "cannot query dataset");
  expect_class<T>(type, loc, name, false);
  std::vector<hsize_t> shape = extent(space);
  std::vector<T> out(static_cast<std::size_t>(element_count(shape)));
  if (!out.empty() && H5Dread(d, Traits<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(loc, name, "cannot read dataset (truncated or corrupt file?)");
  if (dims) *dims = std::move(shape);
  return out;
}

Dataset write_string_dataset(hid_t loc, const std::string& name, const std::string& value) {
  Datatype type = vlen_utf8();
  Dataset d = create_dataset(loc, name, type, {});
  write_string_values(d, false, loc, name, {value}, type);
  return d;
}

Dataset write_strings(hid_t loc, const std::string& name, const std::vector<std::string>& values) {
  Datatype type = vlen_utf8();
  Dataset d = create_dataset(loc, name, type, {values.size()});
  write_string_values(d, false, loc, name, values, type);
  return d;
}

std::string read_string_dataset(hid_t loc, const std::string& name) {
  Dataset d = open_dataset(loc, name);
  auto values = read_string_values(d, false, loc, name);
  if (values.size() != 1) fail(loc, name, "expected one string, found " + std::to_string(values.size()));
  return values.front();
}

std::vector<std::string> read_strings(hid_t loc, const std::string& name) {
  Dataset d = open_dataset(loc, name);
  return read_string_values(d, false, loc, name);
}

template <class T>
void set_attribute(hid_t obj, const std::string& name, T value) {
  Attribute a = create_attribute(obj, name, Traits<T>::file(), {});
  if (H5Awrite(a, Traits<T>::mem(), &value) < 0) fail_attribute(obj, name, "cannot write");
}

template <class T>
void set_attribute_array(hid_t obj, const std::string& name, std::span<const T> values) {
  Attribute a = create_attribute(obj, name, Traits<T>::file(), {values.size()});
  if (!values.empty() && H5Awrite(a, Traits<T>::mem(), values.data()) < 0)
    fail_attribute(obj, name, "cannot write");
}

void set_attribute(hid_t obj, const std::string& name, const std::string& value) {
  Datatype type = vlen_utf8();
  Attribute a = create_attribute(obj, name, type, {});
  write_string_values(a, true, obj, name, {value}, type);
}

void set_attribute(hid_t obj, const std::string& name, const char* value) {
  set_attribute(obj, name, std::string(value));
}

void set_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  Datatype type = vlen_utf8();
  Attribute a = create_attribute(obj, name, type, {values.size()});
  write_string_values(a, true, obj, name, values, type);
}

template <class T>
std::vector<T> read_attribute_array(hid_t obj, const std::string& name) {
  Attribute a = open_attribute(obj, name);
  Datatype type(H5Aget_type(a));
  Dataspace space(H5Aget_space(a));
  if (!type || !space) fail_attribute(obj, name, "cannot query");
  expect_class<T>(type, obj, name, true);
  std::vector<T> out(static_cast<std::size_t>(element_count(extent(space))));
  if (!out.empty() && H5Aread(a, Traits<T>::mem(), out.data()) < 0) fail_attribute(obj, name, "cannot read");
  return out;
}

template <class T>
T read_attribute(hid_t obj, const std::string& name) {
  std::vector<T> v = read_attribute_array<T>(obj, name);
  if (v.size() != 1) fail_attribute(obj, name, "expected one value, found " + std::to_string(v.size()));
  return v.front();
}

std::string read_string_attribute(hid_t obj, const std::string& name) {
  Attribute a = open_attribute(obj, name);
  auto values = read_string_values(a, true, obj, name);
  if (values.size() != 1) fail_attribute(obj, name, "expected one string, found " + std::to_string(values.size()));
  return values.front();
}

std::vector<std::string> read_string_attribute_array(hid_t obj, const std::string& name) {
  Attribute a = open_attribute(obj, name);
  return read_string_values(a, true, obj, name);
}

namespace {

// Creation order where the file indexes it, otherwise alphabetical.
H5_index_t best_index(hid_t obj, bool links) {
  PropList plist;
  switch (H5Iget_type(obj)) {
    case H5I_FILE: plist = PropList(H5Fget_create_plist(obj)); break;
    case H5I_GROUP: plist = PropList(H5Gget_create_plist(obj)); break;
    case H5I_DATASET: plist = PropList(H5Dget_create_plist(obj)); break;
    default: return H5_INDEX_NAME;
  }
  unsigned flags = 0;
  if (!plist) return H5_INDEX_NAME;
  herr_t rc = links ? H5Pget_link_creation_order(plist, &flags) : H5Pget_attr_creation_order(plist, &flags);
  if (rc < 0) {
    H5Eclear2(H5E_DEFAULT);
    return H5_INDEX_NAME;
  }
  return (flags & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
}

herr_t collect_link(hid_t group, const char* name, const H5L_info_t*, void* data) {
  LinkEntry e;
  e.name = name;
  H5O_info_t info;
  // Dangling soft or external links stay "unknown" instead of failing the list.
  if (H5Oget_info_by_name2(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) >= 0) {
    e.type = info.type;
    e.address = info.addr;
  } else {
    H5Eclear2(H5E_DEFAULT);
  }
  static_cast<std::vector<LinkEntry>*>(data)->push_back(std::move(e));
  return 0;
}

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}

}  // namespace

std::vector<LinkEntry> list_links(hid_t group) {
  std::vector<LinkEntry> out;
  hsize_t idx = 0;
  if (H5Literate(group, best_index(group, true), H5_ITER_INC, &idx, collect_link, &out) < 0)
    fail(group, "", "cannot list group");
  return out;
}

std::vector<std::string> attribute_names(hid_t obj) {
  std::vector<std::string> out;
  hsize_t idx = 0;
  if (H5Aiterate2(obj, best_index(obj, false), H5_ITER_INC, &idx, collect_attribute, &out) < 0)
    fail(obj, "", "cannot list attributes");
  return out;
}

Shape dataset_shape(hid_t loc, const std::string& name) {
  Dataset d = open_dataset(loc, name);
  Datatype type(H5Dget_type(d));
  Dataspace space(H5Dget_space(d));
  PropList dcpl(H5Dget_create_plist(d));
  if (!type || !space || !dcpl) fail(loc, name, "cannot query dataset");
  return {extent(space), type_name(type), H5Pget_nfilters(dcpl) > 0};
}

Shape attribute_shape(hid_t obj, const std::string& name) {
  Attribute a = open_attribute(obj, name);
  Datatype type(H5Aget_type(a));
  Dataspace space(H5Aget_space(a));
  if (!type || !space) fail_attribute(obj, name, "cannot query");
  return {extent(space), type_name(type), false};
}

#define RHEO2D_H5_INSTANTIATE(T)                                                                        \
  template Dataset write_dataset<T>(hid_t, const std::string&, std::span<const T>, std::vector<hsize_t>); \
  template std::vector<T> read_dataset<T>(hid_t, const std::string&, std::vector<hsize_t>*);            \
  template void set_attribute<T>(hid_t, const std::string&, T);                                         \
  template void set_attribute_array<T>(hid_t, const std::string&, std::span<const T>);                  \
  template T read_attribute<T>(hid_t, const std::string&);                                              \
  template std::vector<T> read_attribute_array<T>(hid_t, const std::string&);
RHEO2D_H5_INSTANTIATE(double)
RHEO2D_H5_INSTANTIATE(std::int32_t)
RHEO2D_H5_INSTANTIATE(std::int64_t)
RHEO2D_H5_INSTANTIATE(std::uint8_t)
RHEO2D_H5_INSTANTIATE(std::uint32_t)
RHEO2D_H5_INSTANTIATE(std::uint64_t)
#undef RHEO2D_H5_INSTANTIATE

}  // namespace rheo2d::h5
