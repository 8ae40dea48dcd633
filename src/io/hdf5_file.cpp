#include "io/hdf5_file.hpp"

#include "core/error.hpp"

namespace demcal::io {

namespace {

struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

}  // namespace

H5File::H5File(const std::string& path, Mode mode) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by exceptions, not stderr
  if (mode == Mode::Create) file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  else file_ = H5Fopen(path.c_str(), mode == Mode::Read ? H5F_ACC_RDONLY : H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0)
    throw InputError("HDF5 file '" + path + "': cannot " + (mode == Mode::Create ? "create" : "open") +
                     " it (missing, not HDF5, or no permission)");
}

H5File::~H5File() {
  if (file_ >= 0) H5Fclose(file_);
}

void H5File::fail(const std::string& what) const { throw InputError("HDF5 file '" + path_ + "': " + what); }

bool H5File::exists(const std::string& name) const {
  // Check each path component, as H5Lexists requires.
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string part = name.substr(0, pos);
    if (!part.empty() && part != "/" && H5Lexists(file_, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

void H5File::create_group(const std::string& name) {
  if (exists(name)) return;
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle g{H5Gcreate2(file_, name.c_str(), lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  if (g.id < 0) fail("cannot create group '" + name + "'");
}

void H5File::write_raw(const std::string& name, hid_t type, const void* data, int rank, const hsize_t* dims) {
  if (exists(name)) H5Ldelete(file_, name.c_str(), H5P_DEFAULT);
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle space{H5Screate_simple(rank, dims, nullptr), H5Sclose};
  Handle ds{H5Dcreate2(file_, name.c_str(), type, space.id, lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) fail("cannot create dataset '" + name + "'");
  hsize_t total = 1;
  for (int k = 0; k < rank; ++k) total *= dims[k];
  if (total > 0 && H5Dwrite(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write dataset '" + name + "'");
}

void H5File::write(const std::string& name, const std::vector<double>& v) {
  const hsize_t d[1] = {v.size()};
  write_raw(name, H5T_NATIVE_DOUBLE, v.data(), 1, d);
}
void H5File::write(const std::string& name, const std::vector<int>& v) {
  const hsize_t d[1] = {v.size()};
  write_raw(name, H5T_NATIVE_INT, v.data(), 1, d);
}
void H5File::write(const std::string& name, const std::vector<std::int64_t>& v) {
  const hsize_t d[1] = {v.size()};
  write_raw(name, H5T_NATIVE_INT64, v.data(), 1, d);
}
void H5File::write(const std::string& name, const std::vector<Vec3>& v) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const hsize_t d[2] = {v.size(), 3};
  write_raw(name, H5T_NATIVE_DOUBLE, v.data(), 2, d);
}
void H5File::write_bytes(const std::string& name, const std::string& bytes) {
  const hsize_t d[1] = {bytes.size()};
  write_raw(name, H5T_NATIVE_CHAR, bytes.data(), 1, d);
}

std::vector<hsize_t> H5File::dims_of(const std::string& name) const {
  if (!exists(name)) fail("dataset '" + name + "' is missing");
  Handle ds{H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) fail("cannot open dataset '" + name + "'");
  Handle space{H5Dget_space(ds.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return dims;
}

void H5File::read_raw(const std::string& name, hid_t type, void* data) const {
  Handle ds{H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (ds.id < 0 || H5Dread(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot read dataset '" + name + "'");
}

// A vector sized for a dataset of these dimensions, `per` values to an element.
template <class T>
static std::vector<T> sized_for(const std::vector<hsize_t>& dims, hsize_t per) {
  hsize_t n = 1;
  for (auto d : dims) n *= d;
  return std::vector<T>(n / per);
}

std::vector<double> H5File::read_doubles(const std::string& name) const {
  auto v = sized_for<double>(dims_of(name), 1);
  if (!v.empty()) read_raw(name, H5T_NATIVE_DOUBLE, v.data());
  return v;
}
std::vector<int> H5File::read_ints(const std::string& name) const {
  auto v = sized_for<int>(dims_of(name), 1);
  if (!v.empty()) read_raw(name, H5T_NATIVE_INT, v.data());
  return v;
}
std::vector<std::int64_t> H5File::read_int64s(const std::string& name) const {
  auto v = sized_for<std::int64_t>(dims_of(name), 1);
  if (!v.empty()) read_raw(name, H5T_NATIVE_INT64, v.data());
  return v;
}
std::vector<Vec3> H5File::read_vec3s(const std::string& name) const {
  const auto dims = dims_of(name);
  if (!(dims.size() == 2 && dims[1] == 3) && !(dims.size() == 1 && dims[0] == 0))
    fail("dataset '" + name + "' is not an n x 3 array");
  auto v = sized_for<Vec3>(dims, 3);
  if (!v.empty()) read_raw(name, H5T_NATIVE_DOUBLE, v.data());
  return v;
}
std::string H5File::read_bytes(const std::string& name) const {
  auto dims = dims_of(name);
  std::string s(dims.empty() ? 0 : dims[0], '\0');
  if (!s.empty()) read_raw(name, H5T_NATIVE_CHAR, s.data());
  return s;
}

void H5File::write_attr(const std::string& object, const std::string& key, hid_t type, const void* data) {
  if (H5Aexists_by_name(file_, object.c_str(), key.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file_, object.c_str(), key.c_str(), H5P_DEFAULT);
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle a{H5Acreate_by_name(file_, object.c_str(), key.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, type, data) < 0) fail("cannot write attribute '" + key + "' of '" + object + "'");
}

void H5File::set_attr(const std::string& object, const std::string& key, double v) {
  write_attr(object, key, H5T_NATIVE_DOUBLE, &v);
}
void H5File::set_attr(const std::string& object, const std::string& key, std::int64_t v) {
  write_attr(object, key, H5T_NATIVE_INT64, &v);
}
void H5File::set_attr(const std::string& object, const std::string& key, const std::string& v) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, v.empty() ? 1 : v.size());
  const std::string padded = v.empty() ? std::string(1, '\0') : v;
  write_attr(object, key, type.id, padded.data());
}

double H5File::attr_double(const std::string& object, const std::string& key) const {
  Handle a{H5Aopen_by_name(file_, object.c_str(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  double v = 0;
  if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0) fail("attribute '" + key + "' of '" + object + "' is missing");
  return v;
}
std::int64_t H5File::attr_int64(const std::string& object, const std::string& key) const {
  Handle a{H5Aopen_by_name(file_, object.c_str(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  std::int64_t v = 0;
  if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_INT64, &v) < 0) fail("attribute '" + key + "' of '" + object + "' is missing");
  return v;
}
std::string H5File::attr_string(const std::string& object, const std::string& key) const {
  Handle a{H5Aopen_by_name(file_, object.c_str(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0) fail("attribute '" + key + "' of '" + object + "' is missing");
  Handle type{H5Aget_type(a.id), H5Tclose};
  std::string s(H5Tget_size(type.id), '\0');
  if (H5Aread(a.id, type.id, s.data()) < 0) fail("cannot read attribute '" + key + "'");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

void H5File::flush() { H5Fflush(file_, H5F_SCOPE_GLOBAL); }

}  // namespace demcal::io
