#pragma once
// Run the built `navmc` as a child process (no shell, so a signal is seen as a signal), with
// stdout and stderr captured in files; for the robustness tests that check exit codes.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace navmc::robustness {

struct Exit {
  int code = -1;    ///< exit status, -1 if killed by a signal
  int signal = 0;   ///< the signal that ended it, 0 if it exited
  std::string out, err;
  bool exited_with(int c) const { return signal == 0 && code == c; }
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Run `exe args...`; stdout/stderr go to `log_base`.out/.err (kept for a failing test).
inline Exit spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log_base) {
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out = log_base + ".out", err = log_base + ".err";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  Exit e;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    e.err = "posix_spawn failed";
    return e;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  e.out = slurp(out);
  e.err = slurp(err);
  return e;
}

}  // namespace navmc::robustness
