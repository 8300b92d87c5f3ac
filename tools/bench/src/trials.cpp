// One trial = one planner, one scenario, one seed; the workers are forked processes.
#include "bench.hpp"

#include "gapf/planning/planners.hpp"

#include <cstdlib>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gapf::bench {
namespace {

double clockSeconds(bool cpu) {
  timespec ts{};
  clock_gettime(cpu ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

TrialRecord runTrial(const BenchScenario& s, const std::string& planner, std::uint64_t seed, const BenchOptions& opt) {
  planning::PlanResult r;
  TrialRecord t;
  // Every planner is timed here, the same way: from constructing it (OMPL: its SimpleSetup) to the
  // returned path, including its own post-processing, excluding the independent check below.
  const double start_s = clockSeconds(opt.cpu_time);
  double make_s = 0.0;  // of which constructing the planner (diagnostics)
  try {
    if (planner.rfind("ompl-", 0) == 0) {
      r = solveOmpl(planner, s, seed, isAnytime(planner) ? opt.anytime_budget_s : opt.time_limit_s, opt.cpu_time);
    } else {
      auto p = planning::makePlanner(planner, s.configs);
      make_s = clockSeconds(opt.cpu_time) - start_s;
      const planning::PlanningProblem problem{s.world.get(), s.world.get(), s.start_W, s.goal_W, s.safety_radius, seed};
      r = p->solve(problem, planning::StopCondition::after(std::chrono::duration<double>(opt.time_limit_s)));
    }
  } catch (const std::exception& e) {
    // Recorded, not fatal: the run finishes and the exit code reports it.
    std::fprintf(stderr, "ERROR: %s on %s seed %llu: %s\n", planner.c_str(), s.name.c_str(), static_cast<unsigned long long>(seed), e.what());
    r = planning::PlanResult{};
    r.status = planning::PlanStatus::Infeasible;
    t.error = true;
  }
  const double elapsed_s = clockSeconds(opt.cpu_time) - start_s;
  if (std::getenv("GAPF_BENCH_STAGES")) {  // diagnostics: where a planner's time went
    std::fprintf(stderr, "stages %s %s seed %llu:", s.name.c_str(), planner.c_str(), static_cast<unsigned long long>(seed));
    for (const auto& st : r.stats.stage_times) std::fprintf(stderr, " %s %.6f s", st.stage.c_str(), st.seconds);
    std::fprintf(stderr, " construct %.6f s total %.6f s", make_s, elapsed_s);
    std::fprintf(stderr, "; %llu iterations, %llu rejected, %zu tree nodes, %llu candidates\n",
                 static_cast<unsigned long long>(r.stats.iterations), static_cast<unsigned long long>(r.stats.rejected_samples),
                 r.tree.nodes_W.size(), static_cast<unsigned long long>(r.stats.global_candidates));
  }
  t.scenario = s.name;
  t.planner = planner;
  t.seed = seed;
  t.status = t.error ? "error" : std::string(planning::toString(r.status));
  t.seconds = elapsed_s;
  t.length = planning::pathLength(r.path);
  const PathCheck check = checkPath(s, r.path);
  t.collision_free = r.path.empty() || check.ok;  // no path: nothing to collide
  t.clearance = check.min_clearance;
  const bool at_goal = !r.path.empty() && (r.path.back().p_W - s.goal_W).norm() < 1e-6;
  t.success = r.status == planning::PlanStatus::Exact && at_goal && check.ok;
  t.optimal = s.optimal_length;
  t.obstacles = s.obstacle_count;
  return t;
}

namespace {

// Records travel between processes as tab-separated lines (names contain no tabs).
std::string serialise(const TrialRecord& t) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "\t%llu\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%zu\t", static_cast<unsigned long long>(t.seed),
                t.success ? 1 : 0, t.collision_free ? 1 : 0, t.seconds, t.length, t.clearance, t.optimal, t.obstacles);
  return t.scenario + "\t" + t.planner + buf + t.status + "\n";
}

TrialRecord parse(const std::string& line) {
  std::istringstream in(line);
  TrialRecord t;
  std::string field;
  std::getline(in, t.scenario, '\t');
  std::getline(in, t.planner, '\t');
  int success = 0, free = 0;
  in >> t.seed >> success >> free >> t.seconds >> t.length >> t.clearance >> t.optimal >> t.obstacles;
  in.get();
  std::getline(in, t.status);
  if (!in && !in.eof()) throw std::runtime_error("gapf-bench: corrupt worker record: " + line);
  t.success = success != 0;
  t.collision_free = free != 0;
  return t;
}

void report(std::size_t done, std::size_t total, const TrialRecord& t) {
  std::fprintf(stderr, "[%zu/%zu] %-16s %-26s seed %3llu  %-13s %8.4f s  %7.2f m\n", done, total, t.scenario.c_str(),
               t.planner.c_str(), static_cast<unsigned long long>(t.seed), t.status.c_str(), t.seconds, t.length);
}

}  // namespace

std::vector<TrialRecord> runTasks(const std::vector<BenchScenario>& scenarios, const std::vector<Task>& tasks,
                                  const BenchOptions& opt, int jobs, bool progress) {
  std::vector<TrialRecord> out(tasks.size());
  if (jobs <= 1) {
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      out[i] = runTrial(scenarios[tasks[i].scenario], tasks[i].planner, tasks[i].seed, opt);
      if (progress) report(i + 1, tasks.size(), out[i]);
    }
    return out;
  }
  // Worker k runs tasks k, k + jobs, ... and writes its records to a pipe; the parent collects
  // them. Separate processes keep OMPL's process-wide seed generator per trial (README.md).
  std::vector<pid_t> pids;
  std::vector<FILE*> pipes;
  for (int k = 0; k < jobs; ++k) {
    int fd[2];
    if (pipe(fd) != 0) throw std::runtime_error("gapf-bench: pipe() failed");
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("gapf-bench: fork() failed");
    if (pid == 0) {
      close(fd[0]);
      for (FILE* f : pipes) std::fclose(f);
      FILE* w = fdopen(fd[1], "w");
      int code = 0;
      try {
        for (std::size_t i = static_cast<std::size_t>(k); i < tasks.size(); i += static_cast<std::size_t>(jobs)) {
          const TrialRecord t = runTrial(scenarios[tasks[i].scenario], tasks[i].planner, tasks[i].seed, opt);
          std::fprintf(w, "%zu\t%s", i, serialise(t).c_str());
          std::fflush(w);
          if (progress) report(i + 1, tasks.size(), t);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "gapf-bench worker %d: %s\n", k, e.what());
        code = 1;
      }
      std::fclose(w);
      _exit(code);
    }
    close(fd[1]);
    pids.push_back(pid);
    pipes.push_back(fdopen(fd[0], "r"));
  }
  // poll() over every pipe, so that no worker ever blocks on a full pipe.
  std::vector<bool> have(tasks.size(), false);
  std::vector<std::string> buffers(pipes.size());
  std::vector<pollfd> fds;
  for (FILE* f : pipes) fds.push_back({fileno(f), POLLIN, 0});
  std::size_t open_pipes = pipes.size();
  while (open_pipes > 0) {
    if (poll(fds.data(), fds.size(), -1) < 0) throw std::runtime_error("gapf-bench: poll() failed");
    for (std::size_t k = 0; k < fds.size(); ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char chunk[4096];
      const ssize_t n = read(fds[k].fd, chunk, sizeof chunk);
      if (n <= 0) {
        std::fclose(pipes[k]);
        fds[k].fd = -1;
        --open_pipes;
        continue;
      }
      buffers[k].append(chunk, static_cast<size_t>(n));
      std::size_t nl;
      while ((nl = buffers[k].find('\n')) != std::string::npos) {
        const std::string line = buffers[k].substr(0, nl);
        buffers[k].erase(0, nl + 1);
        const auto tab = line.find('\t');
        const std::size_t i = std::stoul(line.substr(0, tab));
        out.at(i) = parse(line.substr(tab + 1));
        have[i] = true;
      }
    }
  }
  bool failed = false;
  for (pid_t pid : pids) {
    int status = 0;
    waitpid(pid, &status, 0);
    failed = failed || !WIFEXITED(status) || WEXITSTATUS(status) != 0;
  }
  for (bool h : have) failed = failed || !h;
  if (failed) throw std::runtime_error("gapf-bench: a worker process failed (see its message above)");
  return out;
}

}  // namespace gapf::bench
