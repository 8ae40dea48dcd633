// SPDX-License-Identifier: GPL-3.0-or-later
// The output folder of a command that writes one run (demcal run): created if needed, locked for
// as long as the command writes it (a second command on the same folder is refused, naming the
// process that holds it), and protected: a folder that holds an earlier run is continued only with
// --resume and replaced only with --force.
#pragma once
#include <filesystem>
#include <string>

namespace demcal::app {

class OutputDirectory {
 public:
  // `marker`: the file whose presence means "an earlier run is here" (e.g. checkpoint.h5).
  // InputError naming the folder for every refusal.
  OutputDirectory(const std::filesystem::path& dir, const std::string& marker, bool resume, bool force);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
  int lock_ = -1;
};

}  // namespace demcal::app
