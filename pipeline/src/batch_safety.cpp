#include "gapf/pipeline/batch_safety.hpp"

#include "gapf/common/atomic_file.hpp"

#include <atomic>
#include "gapf/common/log.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace gapf::pipeline {
namespace fs = std::filesystem;

namespace {

volatile sig_atomic_t g_signal = 0;
// The same event for the planners' StopCondition (a lock-free atomic is safe in a handler).
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);
struct sigaction g_old_int, g_old_term;

extern "C" void onSignal(int sig) {
  if (g_signal == 0) g_signal = sig;
  g_interrupted.store(true, std::memory_order_relaxed);
}

// Staging folders of this sequence left by runs that are gone: ".<name>.tmp.<pid>.<what>".
void removeStaleStaging(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return;
  const std::string prefix = "." + name + ".tmp.";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = f.substr(prefix.size());
    const long pid = std::strtol(rest.c_str(), nullptr, 10);
    // A live other process (a concurrent run on the same --out) keeps its folder.
    if (pid > 0 && pid != ::getpid() && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) continue;
    fs::remove_all(e.path(), ec);
  }
}

// A fresh, empty parent/.<name>.tmp.<pid>.dir beside out_dir (the move into place is then a
// rename within one file system), the stale ones of runs that are gone removed first. `what` names
// out_dir in the error when it is there and is not a folder.
fs::path freshStaging(const fs::path& out_dir, const std::string& what) {
  const fs::path parent = out_dir.has_parent_path() ? out_dir.parent_path() : fs::path(".");
  const std::string name = out_dir.filename().string();
  createDirectories(parent);
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))  // never swapped away and deleted
    throw OutputError("cannot write the " + what + " " + out_dir.string() + ": " + std::strerror(EEXIST) + " (not a folder)", EEXIST);
  removeStaleStaging(parent, name);
  const fs::path staging = parent / ("." + name + ".tmp." + std::to_string(::getpid()) + ".dir");
  fs::remove_all(staging, ec);
  createDirectories(staging);
  return staging;
}

}  // namespace

Interrupted::Interrupted(int sig)
    : std::runtime_error(std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal")),
      signal_(sig) {}

InterruptGuard::InterruptGuard() {
  g_signal = 0;
  g_interrupted.store(false);
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second signal terminates as usual
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int pendingSignal() { return g_signal; }
const std::atomic<bool>* interruptFlag() { return &g_interrupted; }

void throwIfInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

SequenceReport processSequenceAtomically(const SequenceInput& input, const detect::Detector& detector, const RunConfig& cfg,
                                         const fs::path& out_dir, Progress* progress) {
  const fs::path staging = freshStaging(out_dir, "sequence folder");
  std::error_code ec;
  SequenceReport report;
  try {
    report = processSequence(input, detector, cfg, staging, progress);
    throwIfInterrupted();  // nothing of this sequence is in place yet: abandon it whole
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  moveFolderIntoPlace(staging, out_dir);
  return report;
}

StagingFolder stageFolder(const fs::path& out_dir) { return {freshStaging(out_dir, "folder"), out_dir}; }

void moveFolderIntoPlace(const fs::path& staging, const fs::path& out_dir) {
  const fs::path parent = out_dir.has_parent_path() ? out_dir.parent_path() : fs::path(".");
  const std::string tag = "." + out_dir.filename().string() + ".tmp." + std::to_string(::getpid());
  std::error_code ec;
  // Into place: an atomic swap with the earlier result where the file system has one (Linux
  // renameat2 RENAME_EXCHANGE), else two renames (a kill between them leaves the folder absent,
  // which a rerun redoes).
  if (fs::exists(out_dir, ec)) {
    const fs::path old = parent / (tag + ".old");
    fs::remove_all(old, ec);
    if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, out_dir.c_str(), RENAME_EXCHANGE) == 0) {
      fs::remove_all(staging, ec);  // now the earlier result
      return;
    }
    if (std::rename(out_dir.c_str(), old.c_str()) != 0) {
      const int err = errno;
      fs::remove_all(staging, ec);
      throw OutputError("cannot replace " + out_dir.string() + ": " + std::strerror(err), err);
    }
  }
  if (std::rename(staging.c_str(), out_dir.c_str()) != 0) {
    const int err = errno;
    fs::remove_all(staging, ec);
    throw OutputError("cannot move " + staging.string() + " into place at " + out_dir.string() + ": " + std::strerror(err), err);
  }
  fs::remove_all(parent / (tag + ".old"), ec);
}

}  // namespace gapf::pipeline
