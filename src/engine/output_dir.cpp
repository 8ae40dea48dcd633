// SPDX-License-Identifier: GPL-3.0-or-later
#include "engine/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.hpp"

namespace demcal::engine {

namespace fs = std::filesystem;

DirectoryLock::DirectoryLock(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError("output directory '" + dir.string() + "': cannot create it (" +
                     (ec ? ec.message() : std::string("a file of that name exists")) + ")");
  const std::string lock_path = (dir / ".demcal.lock").string();
  fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError("output directory '" + dir.string() + "': cannot write in it (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    std::string holder;
    std::getline(std::ifstream(lock_path), holder);
    ::close(fd_);
    fd_ = -1;
    throw InputError("output directory '" + dir.string() + "' is being written by another demcal process" +
                     (holder.empty() ? "" : " (pid " + holder + ")") + ": wait for it, or choose another with -o");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::write(fd_, pid.data(), pid.size()) < 0) {}  // the pid is only for the message above
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file stays (harmless, and racing a remove is worse)
}

OutputDirectory::OutputDirectory(const fs::path& dir, const std::string& marker, bool resume, bool force)
    : dir_(dir), lock_(dir) {
  const bool earlier = fs::exists(dir_ / marker);
  if (!resume && earlier && !force)
    throw InputError("output directory '" + dir_.string() + "' holds an earlier run (" + marker +
                     "): continue it with --resume, replace it with --force, or choose another with -o");
  if (resume && !earlier)
    throw InputError("--resume: there is no " + marker + " in '" + dir_.string() + "' to continue from");
}

}  // namespace demcal::engine
