#pragma once
// A child process speaking ort-peer.mjs's line protocol over pipes (benchmark only).
#include <string>
#include <vector>

#include <sys/types.h>

namespace gapf::bench {

class PeerProcess {
 public:
  // Starts argv[0] (looked up in PATH) with argv; `ready` is false (and `error` says why) when it
  // could not start or did not answer {"ready": true}.
  explicit PeerProcess(const std::vector<std::string>& argv);
  ~PeerProcess();
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

  bool ready() const { return ready_; }
  const std::string& error() const { return error_; }
  const std::string& hello() const { return hello_; }  // the ready line
  // Sends "run K"; returns the K forward times in ms (empty on failure, error() says why).
  std::vector<double> run(int k);

 private:
  bool send(const std::string& line);
  bool readLine(std::string& line);

  pid_t pid_ = -1;
  int to_child_ = -1, from_child_ = -1;
  std::string buffer_;
  bool ready_ = false;
  std::string error_, hello_;
};

}  // namespace gapf::bench
