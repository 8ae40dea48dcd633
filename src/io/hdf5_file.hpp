// SPDX-License-Identifier: GPL-3.0-or-later
// A thin RAII layer over the HDF5 C API: files, groups, 1-D/2-D datasets of double, int and
// int64, and scalar/string attributes. Every failure throws InputError naming the file and object.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace demcal::io {

class H5File {
 public:
  // Replace: the file is written under a temporary name beside `path` (unique to this process and
  // thread); commit() closes it, every write checked, and renames it over `path`. Without a commit
  // (an exception on the way) the temporary file is removed and `path` keeps its last good version.
  enum class Mode { Create, Read, ReadWrite, Replace };
  H5File(const std::string& path, Mode mode);
  ~H5File();  // closes quietly; call close() or commit() to learn whether the data reached the disk
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  const std::string& path() const { return path_; }
  bool exists(const std::string& name) const;
  void create_group(const std::string& name);  // intermediate groups included

  void write(const std::string& name, const std::vector<double>& v);
  void write(const std::string& name, const std::vector<int>& v);
  void write(const std::string& name, const std::vector<std::int64_t>& v);
  void write(const std::string& name, const std::vector<Vec3>& v);  // n x 3
  void write_bytes(const std::string& name, const std::string& bytes);

  std::vector<double> read_doubles(const std::string& name) const;
  std::vector<int> read_ints(const std::string& name) const;
  std::vector<std::int64_t> read_int64s(const std::string& name) const;
  std::vector<Vec3> read_vec3s(const std::string& name) const;
  std::string read_bytes(const std::string& name) const;
  // Overloads by element type, for generic code (Particles::for_each_named).
  void read(const std::string& name, std::vector<double>& out) const { out = read_doubles(name); }
  void read(const std::string& name, std::vector<int>& out) const { out = read_ints(name); }
  void read(const std::string& name, std::vector<std::int64_t>& out) const { out = read_int64s(name); }
  void read(const std::string& name, std::vector<Vec3>& out) const { out = read_vec3s(name); }

  void set_attr(const std::string& object, const std::string& key, double v);
  void set_attr(const std::string& object, const std::string& key, std::int64_t v);
  void set_attr(const std::string& object, const std::string& key, const std::string& v);
  double attr_double(const std::string& object, const std::string& key) const;
  std::int64_t attr_int64(const std::string& object, const std::string& key) const;
  std::string attr_string(const std::string& object, const std::string& key) const;

  // Each throws OutputError naming the file and the system's reason when HDF5 cannot write.
  void flush();
  void close();
  void commit();  // Mode::Replace: close, then move the finished file into place

 private:
  void write_raw(const std::string& name, hid_t type, const void* data, int rank, const hsize_t* dims);
  void write_attr(const std::string& object, const std::string& key, hid_t type, const void* data);
  std::vector<hsize_t> dims_of(const std::string& name) const;
  void read_raw(const std::string& name, hid_t type, void* data) const;
  static void verify_trailer(const std::string& path, bool strip);  // Mode::Replace's checksum
  [[noreturn]] void fail(const std::string& what) const;            // a read: InputError
  [[noreturn]] void fail_write(const std::string& what) const;      // a write: OutputError with the reason

  std::string path_;
  std::string written_;     // the file HDF5 writes: path_, or the temporary one of Mode::Replace
  bool in_memory_ = false;  // Mode::Replace: HDF5's core driver, the image written by close()
  hid_t file_ = -1;
};

}  // namespace demcal::io
