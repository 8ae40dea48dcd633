// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the demcal executable with arguments (through the shell) and returns its exit status and
// everything it printed (stdout and stderr together).
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace demcal::testing {

struct Ran {
  int status;
  std::string output;
};

// `prefix` goes before the executable (e.g. "mpirun -np 2").
inline Ran run_demcal(const std::string& args, const std::string& prefix = "") {
  static int calls = 0;  // one log per call and process: ctest runs tests side by side
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("demcal_cli_" + std::to_string(getpid()) + "_" + std::to_string(++calls) + ".txt"))
                              .string();
  const int rc =
      std::system((prefix + (prefix.empty() ? "" : " ") + DEMCAL_EXE + " " + args + " > " + log + " 2>&1").c_str());
  std::stringstream s;
  {
    std::ifstream in(log);
    s << in.rdbuf();
  }
  std::filesystem::remove(log);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, s.str()};
}

// An empty directory under the system's temporary directory, unique to this process.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The whole file as text ("" where it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace demcal::testing
