#pragma once
// What keeps a `gapf run` batch safe to stop and to rerun (README "Resume"):
// - each sequence is written into a staging folder beside its final one,
//   OUT/.<sequence>.tmp.<pid>.dir, and renamed into place only when complete, so OUT/<sequence>
//   holds a complete file set (map.bt with its .classes, obstacles.json, path.json, exports) or
//   the previous one, never a mix; a failed sequence's staging folder is removed, and one left
//   by a killed run (its pid gone) is removed by the next run;
// - SIGINT/SIGTERM set a flag (the first one only: a second one kills as usual) that the batch
//   reads between frames, before the outputs and between sequences: the current sequence is
//   abandoned (its staging folder removed) and the run exits 128 + the signal's number; the
//   planners read it too, through their StopCondition.
#include "gapf/pipeline/run.hpp"

#include <atomic>
#include <stdexcept>
#include <string>

namespace gapf::pipeline {

// Thrown when SIGINT/SIGTERM arrived; `signal()` is its number.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int sig);
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Installs the SIGINT/SIGTERM handlers for its lifetime (the previous ones come back after).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// 0, or the first signal that arrived while an InterruptGuard was installed.
int pendingSignal();
// True once a signal arrived: planning stops on it (StopCondition::withCancelFlag), so a signal
// during a long plan abandons the sequence at once instead of after the time limit.
const std::atomic<bool>* interruptFlag();
// Throws Interrupted when a signal is pending.
void throwIfInterrupted();

// A folder written as a whole (a run's sequence, a detect --out): `staging` is
// <parent>/.<name>.tmp.<pid>.dir, created empty (staging folders of runs that are gone removed);
// moveFolderIntoPlace renames it over `out_dir` (an atomic swap with an earlier folder) and
// removes it on failure. Throws OutputError when `out_dir` exists and is not a folder.
struct StagingFolder {
  std::filesystem::path staging, out_dir;
};
StagingFolder stageFolder(const std::filesystem::path& out_dir);
void moveFolderIntoPlace(const std::filesystem::path& staging, const std::filesystem::path& out_dir);

// processSequence into a staging folder, then renamed to `out_dir` (replacing an earlier result).
SequenceReport processSequenceAtomically(const SequenceInput& input, const detect::Detector& detector, const RunConfig& cfg,
                                         const std::filesystem::path& out_dir, Progress* progress);

}  // namespace gapf::pipeline
