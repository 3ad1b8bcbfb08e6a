#include "navmc/montecarlo/session_lock.hpp"

#include "navmc/config/toml_table.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace navmc::mc {

SessionLock::SessionLock(const std::string& results_path) : lock_path_(results_path + ".lock") {
  // A session that lets go unlinks the file while holding the lock; one that opened the old
  // file just before would then hold a lock on a name nobody else sees, so retry until the
  // locked file is the one the path names.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw std::runtime_error(fmt::format("{}: cannot create the session lock file: {}", lock_path_,
                                           std::strerror(errno)));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw ConfigError(fmt::format("{}: another navmc session is writing this file (it holds {}); "
                                      "wait for it to end or stop it first",
                                      results_path, lock_path_));
      throw std::runtime_error(fmt::format("{}: cannot lock: {}", lock_path_, std::strerror(err)));
    }
    struct stat by_fd {}, by_path {};
    if (::fstat(fd, &by_fd) == 0 && ::stat(lock_path_.c_str(), &by_path) == 0 &&
        by_fd.st_dev == by_path.st_dev && by_fd.st_ino == by_path.st_ino) {
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error(lock_path_ + ": the session lock file keeps being replaced");
}

SessionLock::~SessionLock() {
  if (fd_ < 0) return;
  ::unlink(lock_path_.c_str());
  ::close(fd_);
}

}  // namespace navmc::mc
