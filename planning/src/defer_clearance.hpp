#pragma once
// Lets a wrapper that will replace a planner's path (ProcessedPlanner) skip the min_clearance of
// the path it throws away: detail::finishResult on this thread leaves min_clearance at 0 while a
// DeferClearance is alive, and the wrapper computes it on the path it returns. The clearance of
// the raw IAPF path (0.2 m steps, sampled every 5 cm) was about a fifth of G-APF's time on
// paper-complex (perf, issue 12).
namespace gapf::planning::detail {

class DeferClearance {
 public:
  DeferClearance();
  ~DeferClearance();
  DeferClearance(const DeferClearance&) = delete;
  DeferClearance& operator=(const DeferClearance&) = delete;

 private:
  bool previous_;
};

bool clearanceDeferred();

}  // namespace gapf::planning::detail
