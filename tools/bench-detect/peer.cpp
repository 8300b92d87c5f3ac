#include "peer.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <csignal>
#include <cstring>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace gapf::bench {

PeerProcess::PeerProcess(const std::vector<std::string>& argv) {
  int in_pipe[2], out_pipe[2];  // in: parent -> child stdin; out: child stdout -> parent
  if (pipe(in_pipe) != 0 || pipe(out_pipe) != 0) {
    error_ = std::string("pipe: ") + std::strerror(errno);
    return;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in_pipe[0], 0);
  posix_spawn_file_actions_adddup2(&fa, out_pipe[1], 1);
  posix_spawn_file_actions_addclose(&fa, in_pipe[1]);
  posix_spawn_file_actions_addclose(&fa, out_pipe[0]);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = posix_spawnp(&pid_, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(in_pipe[0]);
  close(out_pipe[1]);
  to_child_ = in_pipe[1];
  from_child_ = out_pipe[0];
  if (rc != 0) {
    pid_ = -1;
    error_ = "cannot start " + argv[0] + ": " + std::strerror(rc);
    return;
  }
  std::string line;
  if (!readLine(line)) {
    error_ = argv[0] + " exited before answering";
    return;
  }
  try {
    const auto j = nlohmann::json::parse(line);
    ready_ = j.value("ready", false);
    if (!ready_) error_ = j.value("error", std::string("peer not ready"));
    hello_ = line;
  } catch (const std::exception&) {
    error_ = "unexpected answer from the peer: " + line;
  }
}

PeerProcess::~PeerProcess() {
  if (to_child_ >= 0) {
    if (ready_) send("quit");
    close(to_child_);
  }
  if (from_child_ >= 0) close(from_child_);
  if (pid_ > 0) {
    int status = 0;
    waitpid(pid_, &status, 0);  // it exits on "quit" or at the end of its stdin
  }
}

bool PeerProcess::send(const std::string& line) {
  const std::string s = line + "\n";
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = write(to_child_, s.data() + done, s.size() - done);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool PeerProcess::readLine(std::string& line) {
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return true;
    }
    char chunk[4096];
    const ssize_t n = read(from_child_, chunk, sizeof chunk);
    if (n <= 0) return false;
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

std::vector<double> PeerProcess::run(int k) {
  std::vector<double> ms;
  std::string line;
  if (!ready_ || !send("run " + std::to_string(k)) || !readLine(line)) {
    error_ = "the peer stopped answering";
    return ms;
  }
  try {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("ms")) ms = j["ms"].get<std::vector<double>>();
    else error_ = j.value("error", line);
  } catch (const std::exception&) {
    error_ = "unexpected answer from the peer: " + line;
  }
  return ms;
}

}  // namespace gapf::bench
