#pragma once
// OctoMap prints progress (" done." after writing a tree) straight to the process's stderr,
// bypassing gapf's log facade, so that even `gapf run --quiet` showed it. Around an OctoMap call,
// this captures file descriptor 2 (OctoMap writes through both std::cerr and fprintf) and hands
// the text to the log facade at debug level. Lines gapf's own log wrote in the window (they
// start with "[") are passed back to stderr unchanged. Single-threaded use (gapf run's
// sequence loop); a failure to set up the capture leaves stderr as it is.
#include "gapf/common/log.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

namespace gapf::mapping::detail {

class OctomapChatter {
 public:
  OctomapChatter() {
    std::cerr.flush();
    std::fflush(stderr);
    file_ = std::tmpfile();
    if (!file_) return;
    saved_ = ::dup(STDERR_FILENO);
    if (saved_ < 0 || ::dup2(::fileno(file_), STDERR_FILENO) < 0) {
      if (saved_ >= 0) ::close(saved_);
      saved_ = -1;
      std::fclose(file_);
      file_ = nullptr;
    }
  }
  ~OctomapChatter() {
    if (!file_) return;
    std::cerr.flush();
    std::fflush(stderr);
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    std::string text;
    std::rewind(file_);
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, file_)) > 0;) text.append(buf, n);
    std::fclose(file_);
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty() && line.front() == '[') std::fprintf(stderr, "%s\n", line.c_str());
      else if (line.find_first_not_of(" \t\r") != std::string::npos) log::debug("octomap: {}", line);
    }
    std::fflush(stderr);
  }
  OctomapChatter(const OctomapChatter&) = delete;
  OctomapChatter& operator=(const OctomapChatter&) = delete;

 private:
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

}  // namespace gapf::mapping::detail
