#pragma once
/// @file
/// One writing session per results file. HDF5's own file lock does not cover a campaign: a
/// SWMR writer releases it, and --resume must clear the "open for writing" marks a killed
/// writer leaves, so a second `navmc run` on a live file would open and corrupt it. The
/// session lock is an flock on "<results>.lock", held from before the results file is touched
/// until the session has closed it; the kernel releases it when the process dies, so a killed
/// session never blocks the next one (its stale lock file is simply reused).

#include <string>

namespace navmc::mc {

class SessionLock {
 public:
  /// Take the lock for `results_path`. @throws ConfigError naming the file when another session
  /// holds it, std::runtime_error when the lock file cannot be created
  explicit SessionLock(const std::string& results_path);
  /// Removes the lock file and lets go.
  ~SessionLock();
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

  const std::string& lock_path() const { return lock_path_; }

 private:
  std::string lock_path_;
  int fd_ = -1;
};

}  // namespace navmc::mc
