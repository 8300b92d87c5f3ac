#pragma once
// Runs the real gapf executable for CLI tests: exit code and combined stdout + stderr.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace gapf::testing {

struct CliResult {
  int exit_code = -1;
  std::string output;
};

// Runs a shell command line with its stderr joined to its stdout: the exit code (-1 when it did not
// exit) and everything it printed.
inline CliResult runShell(const std::string& command) {
  CliResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline const std::string kGapfBinary = std::string(GAPF_BINARY_DIR) + "/pipeline/gapf";

inline CliResult runGapf(const std::string& args) { return runShell(kGapfBinary + " " + args); }

// gapf under `ulimit -f blocks` with SIGXFSZ ignored, so that a write past the limit fails with
// EFBIG, a device error as a full quota is (exit 4).
inline CliResult runGapfUnderFileSizeLimit(const std::string& args, int blocks) {
  return runShell("sh -c 'trap \"\" XFSZ; ulimit -f " + std::to_string(blocks) + "; exec " + kGapfBinary + " " + args + "'");
}

// gapf with stdout into `out_file` and stderr into `err_file` apart; returns the exit code.
inline int runGapfRedirected(const std::string& args, const std::filesystem::path& out_file, const std::filesystem::path& err_file) {
  const std::string cmd = kGapfBinary + " " + args + " >" + out_file.string() + " 2>" + err_file.string();
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts gapf itself (no shell between, so a signal sent to the pid reaches it) with stdout and
// stderr going to `log`; returns the child's pid (negative if fork failed).
inline pid_t spawnGapf(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const std::string& gapf = kGapfBinary;
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fd, 1);
  dup2(fd, 2);
  std::vector<std::string> words = args;
  std::vector<char*> argv{const_cast<char*>(gapf.c_str())};
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execv(gapf.c_str(), argv.data());
  _exit(127);
}

// The same, for an argument string split at white space (no quoting).
inline pid_t spawnGapf(const std::string& args, const std::filesystem::path& log) {
  std::vector<std::string> words;
  std::istringstream ss(args);
  for (std::string w; ss >> w;) words.push_back(w);
  return spawnGapf(words, log);
}

}  // namespace gapf::testing
