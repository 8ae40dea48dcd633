// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/replaced_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "core/error.hpp"

namespace demcal {

std::string temporary_for(const std::string& path) {
  std::ostringstream tmp;
  tmp << path << ".tmp." << ::getpid() << "." << std::this_thread::get_id();
  return tmp.str();
}

void remove_stale_temporaries(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string prefix = p.filename().string() + ".tmp.";
  std::error_code ec;
  const auto dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) std::filesystem::remove(e.path(), ec);
  }
}

void write_whole_file(const std::string& path, const char* data, std::size_t n, const std::string& what) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(what + " '" + path + "': cannot create it: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, data + done, n - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const std::string reason = w < 0 ? std::strerror(errno) : "the disk took no more bytes";
      ::close(fd);
      ::unlink(path.c_str());
      throw OutputError(what + " '" + path + "': cannot write it (" + std::to_string(done) + " of " +
                        std::to_string(n) + " bytes written): " + reason);
    }
    done += static_cast<std::size_t>(w);
  }
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(path.c_str());
    throw OutputError(what + " '" + path + "': cannot write it: " + reason);
  }
}

void replace_file(const std::string& path, std::string_view bytes, const std::string& what) {
  remove_stale_temporaries(path);
  const std::string tmp = temporary_for(path);
  try {
    write_whole_file(tmp, bytes.data(), bytes.size(), what);
  } catch (const OutputError& e) {
    throw OutputError(std::string(e.what()) + "; '" + path + "' is kept as it was");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw OutputError(what + " '" + path + "': cannot move the finished file '" + tmp +
                      "' into place: " + ec.message());
  }
}

}  // namespace demcal
