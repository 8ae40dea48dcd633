// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/hdf5_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/replaced_file.hpp"

namespace demcal::io {

namespace {

// The system's reason for HDF5's last failure: its file driver records the errno text in the
// innermost entry of the error stack ("... errno = 28, error message = 'No space left on
// device'"); otherwise the innermost description.
herr_t collect_entry(unsigned, const H5E_error2_t* e, void* out) {
  auto& v = *static_cast<std::vector<std::string>*>(out);
  if (e && e->desc) v.emplace_back(e->desc);
  return 0;
}

std::string hdf5_reason() {
  std::vector<std::string> entries;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_entry, &entries);
  H5Eclear2(H5E_DEFAULT);
  for (const auto& d : entries) {
    const auto at = d.find("error message = '");
    if (at != std::string::npos) {
      const std::string m = d.substr(at + 17);
      return m.substr(0, m.find('\''));
    }
  }
  return entries.empty() ? std::string("HDF5 gave no reason") : entries.front();
}

// HDF5 closes every file still open when the process exits (its atexit hook). A file written in
// place whose write failed (a full disk, a file-size limit) cannot be flushed, so its close fails
// and the id stays open; HDF5 1.10's exit-time clean-up of it then crashed (SIGSEGV after demcal had
// printed its output error). Every H5File closes its file itself (the destructor), so the hook has
// nothing to do: it is turned off before the library starts. (A call after HDF5 has started, e.g.
// through another library, does nothing.)
void hdf5_without_exit_hook() {
  static const bool once = [] {
    H5dont_atexit();
    return true;
  }();
  (void)once;
}

struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

}  // namespace

H5File::H5File(const std::string& path, Mode mode) : path_(path), written_(path), in_memory_(mode == Mode::Replace) {
  hdf5_without_exit_hook();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by exceptions, not stderr
  if (mode == Mode::Replace) {
    remove_stale_temporaries(path);
    written_ = temporary_for(path);
  }
  const bool create = mode == Mode::Create || mode == Mode::Replace;
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  // Mode::Replace builds the file in memory (HDF5's core driver, no backing store) and commit()
  // writes its image with checked system calls: a full disk is then an error demcal reports,
  // never a failure inside HDF5's own clean-up (which crashed at exit, HDF5 1.10).
  if (mode == Mode::Replace) H5Pset_fapl_core(fapl, 1 << 20, 0);
  if (!create) verify_trailer(path, mode == Mode::ReadWrite);
  if (create)
    file_ = H5Fcreate(written_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  else
    file_ = H5Fopen(path.c_str(), mode == Mode::Read ? H5F_ACC_RDONLY : H5F_ACC_RDWR, fapl);
  H5Pclose(fapl);
  if (file_ >= 0) return;
  const std::string reason = hdf5_reason();
  if (create || mode == Mode::ReadWrite)
    throw OutputError("HDF5 file '" + written_ + "': cannot " + (create ? "create" : "open for writing") +
                      " it: " + reason);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError("HDF5 file '" + path + "': it does not exist");
  throw InputError("HDF5 file '" + path + "': cannot open it (not an HDF5 file, damaged, or no permission: " + reason +
                   ")");
}

H5File::~H5File() {
  if (file_ >= 0) {
    H5Fclose(file_);
    H5Eclear2(H5E_DEFAULT);
  }
  if (written_ != path_) {  // an uncommitted replacement: the last good file stays
    std::error_code ec;
    std::filesystem::remove(written_, ec);
  }
}

namespace {

// A file written by Mode::Replace ends with a trailer after the HDF5 image (HDF5 ignores bytes past
// its end of allocation): 8 bytes "DMCHASH1" and the FNV-1a-64 hash of the image, so that any
// damaged byte (data, metadata or free space) is found when the file is opened. Files without the
// trailer (earlier demcal, or written in place) are read unchecked.
constexpr char kTrailerMagic[8] = {'D', 'M', 'C', 'H', 'A', 'S', 'H', '1'};
constexpr std::size_t kTrailer = 16;

std::uint64_t image_hash(const char* p, std::size_t n) { return fnv1a(p, n); }

}  // namespace

void H5File::verify_trailer(const std::string& path, bool strip) {
  // Only the last 16 bytes are read first: a file written in place (snapshots, PIV results) has no
  // trailer and is not read through again at every open.
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return;  // the open below reports it
  char tail[kTrailer];
  const bool has = std::fseek(f, -static_cast<long>(kTrailer), SEEK_END) == 0 &&
                   std::fread(tail, 1, kTrailer, f) == kTrailer && std::memcmp(tail, kTrailerMagic, 8) == 0;
  if (!has) {
    std::fclose(f);
    return;
  }
  std::vector<char> bytes;
  std::rewind(f);
  char buf[1 << 16];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
  std::fclose(f);
  std::uint64_t stored = 0;
  std::memcpy(&stored, tail + 8, 8);
  if (bytes.size() < kTrailer || stored != image_hash(bytes.data(), bytes.size() - kTrailer))
    throw InputError("HDF5 file '" + path + "': damaged (its checksum does not match its contents)");
  // In-place writes would leave the checksum stale: the file is then an ordinary HDF5 file.
  if (strip) std::filesystem::resize_file(path, bytes.size() - kTrailer);
}

void H5File::flush() {
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) {
    const std::string reason = hdf5_reason();
    throw OutputError("HDF5 file '" + written_ + "': cannot write it: " + reason);
  }
}

void H5File::close() {
  if (file_ < 0) return;
  if (in_memory_) {
    // flushed first: without it the image lacks the metadata still in HDF5's cache
    const bool flushed = H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0;
    const ssize_t n = flushed ? H5Fget_file_image(file_, nullptr, 0) : -1;
    std::vector<char> image(n > 0 ? static_cast<std::size_t>(n) + kTrailer : 0);
    const bool got = n > 0 && H5Fget_file_image(file_, image.data(), static_cast<std::size_t>(n)) == n;
    if (got) {
      const std::uint64_t h = image_hash(image.data(), static_cast<std::size_t>(n));
      std::memcpy(image.data() + n, kTrailerMagic, 8);
      std::memcpy(image.data() + n + 8, &h, 8);
    }
    const std::string reason = got ? "" : hdf5_reason();
    H5Fclose(file_);
    file_ = -1;
    if (!got) throw OutputError("HDF5 file '" + written_ + "': cannot assemble it in memory: " + reason);
    write_whole_file(written_, image.data(), image.size(), "HDF5 file");
    return;
  }
  const herr_t flushed = H5Fflush(file_, H5F_SCOPE_GLOBAL);
  std::string reason = flushed < 0 ? hdf5_reason() : "";
  const herr_t closed = H5Fclose(file_);
  if (closed < 0 && reason.empty()) reason = hdf5_reason();
  file_ = -1;
  if (flushed < 0 || closed < 0) throw OutputError("HDF5 file '" + written_ + "': cannot write it: " + reason);
}

void H5File::commit() {
  close();
  if (written_ == path_) return;
  // Fault injection for the crash tests: DEMCAL_FAULT_KILL_AT_COMMIT=N kills this process (SIGKILL,
  // as a power cut or kill -9 would) between writing its N-th replacement file and renaming it.
  static std::atomic<long> commits{0};
  if (const char* at = std::getenv("DEMCAL_FAULT_KILL_AT_COMMIT"))
    if (++commits == std::strtol(at, nullptr, 10)) ::kill(::getpid(), SIGKILL);
  std::error_code ec;
  std::filesystem::rename(written_, path_, ec);
  if (ec)
    throw OutputError("HDF5 file '" + path_ + "': cannot move the finished file '" + written_ +
                      "' into place: " + ec.message());
  written_ = path_;
}

void H5File::fail_write(const std::string& what) const {
  const std::string reason = hdf5_reason();
  throw OutputError("HDF5 file '" + written_ + "': " + what + ": " + reason);
}

void H5File::fail(const std::string& what) const { throw InputError("HDF5 file '" + written_ + "': " + what); }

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
  if (g.id < 0) fail_write("cannot create group '" + name + "'");
}

void H5File::write_raw(const std::string& name, hid_t type, const void* data, int rank, const hsize_t* dims) {
  if (exists(name)) H5Ldelete(file_, name.c_str(), H5P_DEFAULT);
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle space{H5Screate_simple(rank, dims, nullptr), H5Sclose};
  hsize_t total = 1;
  for (int k = 0; k < rank; ++k) total *= dims[k];
  Handle ds{H5Dcreate2(file_, name.c_str(), type, space.id, lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) fail_write("cannot create dataset '" + name + "'");
  if (total > 0 && H5Dwrite(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail_write("cannot write dataset '" + name + "'");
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
    fail("cannot read dataset '" + name + "' (damaged: " + hdf5_reason() + ")");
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
  if (a.id < 0 || H5Awrite(a.id, type, data) < 0)
    fail_write("cannot write attribute '" + key + "' of '" + object + "'");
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
  if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0)
    fail("attribute '" + key + "' of '" + object + "' is missing");
  return v;
}
std::int64_t H5File::attr_int64(const std::string& object, const std::string& key) const {
  Handle a{H5Aopen_by_name(file_, object.c_str(), key.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  std::int64_t v = 0;
  if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_INT64, &v) < 0)
    fail("attribute '" + key + "' of '" + object + "' is missing");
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

}  // namespace demcal::io
