#include "navmc/config/python_script.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>

namespace navmc {
namespace {

// append/push_back only: operator+ on these short literals trips GCC 12's false -Wrestrict.
std::string shell_quote(const std::string& s) {
  std::string q;
  q.push_back('\'');
  for (char c : s) {
    if (c == '\'')
      q.append("'\\''");
    else
      q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

}  // namespace

std::vector<std::string> python_candidates(const std::string& wanted) {
  std::vector<std::string> c;
  if (!wanted.empty()) c.push_back(wanted);
  if (const char* e = std::getenv("NAVMC_PYTHON"); e && *e) c.emplace_back(e);
  c.emplace_back("python3");
  c.emplace_back("/usr/bin/python3");
  return c;
}

std::string find_python(const std::string& wanted, const std::vector<std::string>& modules, std::string& why_not) {
  std::string imports = "import ";
  for (std::size_t i = 0; i < modules.size(); ++i) imports.append(i ? ", " : "").append(modules[i]);
  for (const std::string& c : python_candidates(wanted)) {
    std::string log;
    if (run_python(c, {"-c", imports}, log) == 0) return c;
    why_not.append(c).append(": ").append(log.empty() ? std::string("not runnable") : log.substr(0, log.find('\n')));
    why_not.append("; ");
  }
  return "";
}

int run_python(const std::string& python, const std::vector<std::string>& args, std::string& output) {
  std::string cmd = shell_quote(python);
  for (const std::string& a : args) cmd.append(" ").append(shell_quote(a));
  cmd += " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) output += buf;
  const int st = pclose(p);
  // 127: the shell found no such interpreter.
  if (!WIFEXITED(st) || WEXITSTATUS(st) == 127) return -1;
  return WEXITSTATUS(st);
}

std::string find_plot_script(const std::string& name, const std::string& given, const char* env_var,
                             const std::string& source_tree_dir, std::string& tried) {
  namespace fs = std::filesystem;
  tried.clear();
  if (!given.empty()) return given;
  if (env_var != nullptr) {
    if (const char* e = std::getenv(env_var); e && *e) return e;
  }
  const fs::path rel = fs::path("analysis") / "plots" / name;
  std::vector<fs::path> places;
  if (const char* src = std::getenv("NAVMC_SOURCE_DIR"); src && *src) places.push_back(fs::path(src) / rel);
  std::error_code ec;
  const fs::path exe_dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  if (!ec && !exe_dir.empty()) {
    places.push_back(exe_dir.parent_path() / "share" / "navmc" / "plots" / name);
    fs::path dir = exe_dir;
    for (int up = 0; up < 5 && !dir.empty(); ++up, dir = dir.parent_path()) places.push_back(dir / rel);
  }
  places.push_back(fs::current_path(ec) / rel);
  if (!source_tree_dir.empty()) places.push_back(fs::path(source_tree_dir) / rel);
  for (const fs::path& p : places) {
    if (fs::exists(p, ec)) return p.string();
    if (!tried.empty()) tried.append(", ");
    tried.append(p.string());
  }
  return {};
}

}  // namespace navmc
