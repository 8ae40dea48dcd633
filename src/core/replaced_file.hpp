// SPDX-License-Identifier: GPL-3.0-or-later
// Writing a file so that a full disk, a file-size limit or a kill never leaves it half written:
// the bytes go to a temporary beside it (`path.tmp.<pid>.<thread>`), every write(2) and close(2) is
// checked, and only a whole temporary is renamed over `path`. On failure the temporary is removed,
// the previous file at `path` stays as it was, and an OutputError names the file and the system's
// reason. The HDF5 files (io/hdf5_file), the PNG images (piv/image) and every text, CSV and
// picture output use it.
#pragma once
#include <cstddef>
#include <sstream>
#include <string>
#include <string_view>

namespace demcal {

// The temporary a replacement of `path` is written to by this process and thread.
std::string temporary_for(const std::string& path);

// Removes the temporaries of `path` left by processes that no longer run (killed while writing).
void remove_stale_temporaries(const std::string& path);

// Creates (or truncates) `path` and writes `n` bytes to it, checking every call; on failure the
// file is removed and an OutputError says "<what> '<path>': cannot write it (k of n bytes written): reason".
void write_whole_file(const std::string& path, const char* data, std::size_t n, const std::string& what = "file");

// Replaces `path` by `bytes` as described above (what: how the message names the file).
void replace_file(const std::string& path, std::string_view bytes, const std::string& what = "file");

// A text output built like a stream and written by commit() through replace_file: if anything
// throws before commit(), the file at `path` is left as it was.
//   ReplacedFile f(out + "/result.toml");
//   f << "[fit]\n" << ...;
//   f.commit();
class ReplacedFile : public std::ostringstream {
 public:
  explicit ReplacedFile(std::string path) : path_(std::move(path)) {}
  void commit() { replace_file(path_, view()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace demcal
