// SPDX-License-Identifier: GPL-3.0-or-later
#include "app/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.hpp"

namespace demcal::app {

namespace fs = std::filesystem;

OutputDirectory::OutputDirectory(const fs::path& dir, const std::string& marker, bool resume, bool force) : dir_(dir) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw InputError("output directory '" + dir_.string() + "': cannot create it (" +
                     (ec ? ec.message() : std::string("a file of that name exists")) + ")");
  const std::string lock_path = (dir_ / ".demcal.lock").string();
  lock_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_ < 0)
    throw InputError("output directory '" + dir_.string() + "': cannot write in it (" + std::strerror(errno) + ")");
  if (::flock(lock_, LOCK_EX | LOCK_NB) != 0) {
    std::string holder;
    std::getline(std::ifstream(lock_path), holder);
    ::close(lock_);
    lock_ = -1;
    throw InputError("output directory '" + dir_.string() + "' is being written by another demcal process" +
                     (holder.empty() ? "" : " (pid " + holder + ")") + ": wait for it, or choose another with -o");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_, 0) != 0 || ::write(lock_, pid.data(), pid.size()) < 0) {
  }  // the pid is only for the message above
  const bool earlier = fs::exists(dir_ / marker);
  if (!resume && earlier && !force)
    throw InputError("output directory '" + dir_.string() + "' holds an earlier run (" + marker +
                     "): continue it with --resume, replace it with --force, or choose another with -o");
  if (resume && !earlier)
    throw InputError("--resume: there is no " + marker + " in '" + dir_.string() + "' to continue from");
}

OutputDirectory::~OutputDirectory() {
  if (lock_ >= 0) ::close(lock_);  // releases the lock; the file stays (harmless, and racing a remove is worse)
}

}  // namespace demcal::app
