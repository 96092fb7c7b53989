// Runs the built volrender executable for command-line tests: exit code, stdout and stderr.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace vr::test {

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `args` is appended to the executable path as shell words (quote paths yourself if needed).
// `env` is prepended as VAR=value words.
inline CliResult run_volrender(const std::string& args, const std::string& env = "") {
  static int counter = 0;
  const std::string base = "/tmp/vr_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string cmd = env + (env.empty() ? "" : " ") + "'" VOLRENDER_EXE "' " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(base + ".out");
  r.err = read_text(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

// Starts volrender `args` in the background with its stderr in `err_path`, sends it SIGINT once
// `marker` shows on that stderr (waiting at most 60 s, or less if it exits first), and returns
// its exit code (-1 if it did not exit normally). Interrupts land mid-work on any device speed.
inline int interrupt_volrender(const std::string& args, const std::string& err_path, const std::string& marker) {
  const std::string cmd = "'" VOLRENDER_EXE "' " + args + " 2>'" + err_path + "' & pid=$!; i=0; "
                          "while [ $i -lt 1200 ] && ! grep -q '" + marker + "' '" + err_path + "' && kill -0 $pid 2>/dev/null; "
                          "do sleep 0.05; i=$((i+1)); done; kill -INT $pid; wait $pid";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Number of lines in s (a final line without '\n' counts).
inline int line_count(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n + (!s.empty() && s.back() != '\n');
}

}  // namespace vr::test
