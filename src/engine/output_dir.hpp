// SPDX-License-Identifier: GPL-3.0-or-later
// The output folder of a command that writes one run (demcal run): created if needed, locked for
// as long as the command writes it (a second command on the same folder is refused, naming the
// process that holds it), and protected: a folder that holds an earlier run is continued only with
// --resume and replaced only with --force.
#pragma once
#include <filesystem>
#include <string>

namespace demcal::engine {

// A folder locked for as long as this object lives: created if needed; a second demcal on the same
// folder is refused (InputError naming the process that holds it). Every command that writes a
// folder of results takes one (issue 30 item 18: two sweeps into one folder both said they had
// written sweep.csv, and the first one's results were gone). Under mpirun only rank 0 takes it
// (the others write their own .rank<N> folders).
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::filesystem::path& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

class OutputDirectory {
 public:
  // `marker`: the file whose presence means "an earlier run is here" (e.g. checkpoint.h5).
  // InputError naming the folder for every refusal.
  OutputDirectory(const std::filesystem::path& dir, const std::string& marker, bool resume, bool force);
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
  DirectoryLock lock_;
};

}  // namespace demcal::engine
