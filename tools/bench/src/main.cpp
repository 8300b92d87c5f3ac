// gapf-bench: the paper's Tables 4 and 5 rerun with the seven planners and OMPL's planners through
// the same World, random worlds of 10 to 10,000 obstacles, and Moving AI voxel problems.
// README.md documents the commands and what each figure means.
#include "bench.hpp"

#include "gapf/common/atomic_file.hpp"
#include "gapf/common/log.hpp"
#include "gapf/planning/json_adapter.hpp"
#include "gapf/planning/planners.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>

using namespace gapf;
using namespace gapf::bench;

namespace {

// The paper's Tables 4 and 5 (average time s, average length m; SPEC "What the paper reports").
const std::map<std::string, std::map<std::string, std::pair<std::string, std::string>>> kPaper = {
    {"paper-simple",
     {{"apf", {"1.244", "18.195"}}, {"iapf", {"1.061", "17.432"}}, {"rrt", {"1.983", "32.239"}}, {"irrt", {"1.474", "32.126"}},
      {"apf_pso", {"1.178", "19.546"}}, {"mod_rrt_star", {"2.049", "31.517"}}, {"gapf", {"0.956", "25.703"}}}},
    {"paper-complex",
     {{"apf", {"failure", "failure"}}, {"iapf", {"8.123", "33.706"}}, {"rrt", {"7.106", "65.336"}}, {"irrt", {"5.998", "64.785"}},
      {"apf_pso", {"7.835", "35.741"}}, {"mod_rrt_star", {"4.459", "44.724"}}, {"gapf", {"2.989", "42.945"}}}}};

const Summary* find(const std::vector<Summary>& v, const std::string& scenario, const std::string& planner) {
  for (const auto& s : v)
    if (s.scenario == scenario && s.planner == planner) return &s;
  return nullptr;
}

std::string num(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gapf-bench: planners x scenarios x seeds; tables as CSV and Markdown, a Fig. 10/14-style PNG"};
  std::size_t trials = 100, random_trials = 20, movingai_problems = 10, voxel_problems = 10;
  bool no_voxel = false;
  std::vector<std::string> voxel_kinds{"maze", "forest", "halls"};
  std::size_t halls_maps = 2;
  std::string write_maps;
  std::string planners_json;
  bool quick = false, no_ompl = false, no_random = false, no_spec = false;
  int jobs = 1;
  std::string out_dir = "bench-results";
  std::string scenario_dir = GAPF_BENCH_SCENARIO_DIR;
  std::vector<std::size_t> random_counts{10, 100, 1000, 10000};
  std::vector<std::string> movingai;
  std::vector<std::string> planners;
  BenchOptions opt;
  bool budget_set = false, limit_set = false;
  app.add_option("--trials", trials, "Trials (seeds 1..N) per planner on the SPEC worlds")->capture_default_str();
  app.add_option("--random-trials", random_trials, "Trials per planner on each random world")->capture_default_str();
  app.add_option("--random-counts", random_counts, "Obstacle counts of the random worlds")->capture_default_str();
  app.add_option("--movingai", movingai, "Moving AI .3dscen file(s); its map is read from beside it");
  app.add_option("--movingai-problems", movingai_problems, "Problems per .3dscen, spread evenly over the file")->capture_default_str();
  app.add_option("--planners", planners, "Planners to run (default: the seven and the OMPL ones)");
  app.add_flag("--no-ompl", no_ompl, "Leave the OMPL planners out");
  app.add_flag("--no-random", no_random, "Leave the random worlds out");
  app.add_flag("--no-spec", no_spec, "Leave the SPEC worlds out");
  app.add_option("--voxel-problems", voxel_problems, "Problems per generated voxel world (maze, forest; 3 seeds each)")
      ->capture_default_str();
  app.add_flag("--no-voxel", no_voxel, "Leave the generated voxel worlds (maze, forest, halls) out");
  bool kinds_set = false;
  app.add_option("--voxel-kinds", voxel_kinds, "Generated voxel worlds to run: maze, forest, halls (--quick: maze, forest)")
      ->capture_default_str()
      ->each([&](const std::string&) { kinds_set = true; });
  app.add_option("--halls-maps", halls_maps, "Halls-and-doors maps (world seeds 1..N)")->capture_default_str();
  app.add_option("--planners-json", planners_json,
                 "Planner parameters for every scenario, as a scenario file's \"planners\" object, e.g. '{\"gapf\": {\"connect\": {\"range\": 10}}}'");
  app.add_option("--write-maps", write_maps, "Also write each generated voxel map as a Moving AI .3dmap and its problems as a .3dscen into this folder");
  app.add_option("--scenario-dir", scenario_dir, "Folder with paper-simple.json and paper-complex.json")->capture_default_str();
  app.add_option("--jobs", jobs, "Worker processes (trials are timed inside one process each)")->capture_default_str();
  app.add_option("--time-limit", opt.time_limit_s, "Give-up time of our planners and RRTConnect [s]")->each([&](const std::string&) { limit_set = true; });
  app.add_option("--budget", opt.anytime_budget_s, "Fixed budget of RRT*, Informed RRT*, BIT* [s]")->each([&](const std::string&) { budget_set = true; });
  app.add_option("--out", out_dir, "Output folder (trials.csv, summary.csv, summary.md, <scenario>.png)")->capture_default_str();
  app.add_flag("--cpu-time", opt.cpu_time, "Time trials, and the OMPL planners' limits and budgets, by the worker thread's CPU time (steadier on a shared machine) instead of wall time");
  app.add_flag("--quick", quick, "CI smoke run: 2 trials, 1 per random world, small budgets");
  CLI11_PARSE(app, argc, argv);
  log::setLevel(log::Level::Warn);

  if (quick) {
    trials = std::min<std::size_t>(trials, 2);
    random_trials = 1;
    movingai_problems = std::min<std::size_t>(movingai_problems, 2);
    voxel_problems = std::min<std::size_t>(voxel_problems, 1);
    if (!budget_set) opt.anytime_budget_s = 0.05;
    if (!limit_set) opt.time_limit_s = 5.0;
    // The halls maps take seconds per problem for the sampling planners; tests/bench runs every
    // planner on a small one instead.
    if (!kinds_set) voxel_kinds = {"maze", "forest"};
  }
  if (planners.empty()) {
    planners = planning::plannerNames();
    if (!no_ompl)
      for (const auto& n : omplPlannerNames()) planners.push_back(n);
  }
  const std::string budget_label = "(" + num("%g", opt.anytime_budget_s) + " s)";

  try {
    std::vector<BenchScenario> scenarios;
    std::vector<Task> tasks;
    auto add_tasks = [&](std::size_t scenario, std::size_t n, bool with_anytime) {
      for (const auto& p : planners) {
        if (isAnytime(p) && !with_anytime) continue;
        for (std::uint64_t seed = 1; seed <= n; ++seed) tasks.push_back({scenario, p, seed});
      }
    };
    if (!no_spec)
      for (const char* name : {"paper-simple", "paper-complex"}) {
        scenarios.push_back(loadSpecScenario(std::filesystem::path(scenario_dir) / (std::string(name) + ".json")));
        add_tasks(scenarios.size() - 1, trials, true);
      }
    if (!no_random)
      for (std::size_t n : random_counts) {
        scenarios.push_back(makeRandomScenario(n));
        // The anytime planners always use their whole budget: their time does not scale, so the
        // scaling table leaves them out.
        add_tasks(scenarios.size() - 1, random_trials, false);
      }
    for (const auto& file : movingai)
      for (auto& s : loadMovingAiScenarios(file, movingai_problems)) {
        scenarios.push_back(std::move(s));
        add_tasks(scenarios.size() - 1, quick ? 1 : 3, true);
      }
    if (!no_voxel && voxel_problems > 0)
      for (const std::string& kind : voxel_kinds) {
        const std::size_t maps = kind == "halls" ? halls_maps : 1;
        for (std::uint64_t world_seed = 1; world_seed <= maps; ++world_seed) {
          if (!write_maps.empty()) writeVoxelMazeFiles(kind, voxel_problems, world_seed, write_maps);
          for (auto& s : makeVoxelMazeScenarios(kind, voxel_problems, world_seed)) {
            scenarios.push_back(std::move(s));
            add_tasks(scenarios.size() - 1, quick ? 1 : 3, true);
          }
        }
      }
    if (!planners_json.empty()) {
      const auto j = nlohmann::json::parse(planners_json);
      for (auto& s : scenarios) planning::applyPlannerJson(j, "--planners-json", s.configs);
    }
    std::fprintf(stderr, "gapf-bench: %zu trials over %zu scenarios, %d job(s)\n", tasks.size(), scenarios.size(), jobs);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<TrialRecord> records = runTasks(scenarios, tasks, opt, jobs, true);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto& r : records)
      if (isAnytime(r.planner)) r.planner += budget_label;
    const std::vector<Summary> summaries = summarise(records);

    // Markdown: the machine, then the headline comparisons, then every table.
    std::string md = "# gapf-bench results\n\n";
    md += "Machine: " + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs, " + cpuModel() + "; " +
          std::to_string(jobs) + " worker process(es); wall time " + num("%.1f", wall) + " s. Times are " +
          (opt.cpu_time ? std::string("the worker thread's CPU time (also the OMPL planners' limits and budgets)") : std::string("wall-clock (steady_clock)")) +
          " per trial, from constructing the planner to its returned path, the same for every planner; our planners and RRTConnect stop after " + num("%g", opt.time_limit_s) +
          " s, RRT*/Informed RRT*/BIT* run their fixed budget " + budget_label + ". Lengths and clearances are over trials " +
          "that reached the goal with a path the independent checker accepts.\n";
    for (const char* sc : {"paper-simple", "paper-complex"}) {
      if (!find(summaries, sc, "gapf")) continue;
      md += std::string("\n## ") + sc + ": ours beside the paper\n\n| planner | success | avg time s | median time s | paper avg time s | avg length m | paper avg length m |\n|---|---|---|---|---|---|---|\n";
      for (const auto& s : summaries) {
        if (s.scenario != sc) continue;
        const auto& paper = kPaper.at(sc);
        const auto it = paper.find(s.planner);
        md += "| " + s.planner + " | " + std::to_string(s.successes) + "/" + std::to_string(s.trials) + " | " + num("%.4f", s.t_avg) +
              " | " + num("%.4f", s.t_median) + " | " + (it != paper.end() ? it->second.first : "–") + " | " +
              (s.successes ? num("%.3f", s.length_avg) : "–") + " | " + (it != paper.end() ? it->second.second : "–") + " |\n";
      }
      const Summary* g = find(summaries, sc, "gapf");
      const Summary* rc = find(summaries, sc, "ompl-rrtconnect+simplify");
      const Summary* ir = find(summaries, sc, "ompl-informed-rrtstar" + budget_label);
      md += "\n";
      if (g && rc)
        md += "- G-APF median time / RRTConnect+simplify median time: " + num("%.3f", g->t_median / rc->t_median) +
              " (target <= 1)\n";
      if (g && ir && ir->successes)
        md += "- G-APF avg length / Informed RRT*" + budget_label + " avg length: " + num("%.3f", g->length_avg / ir->length_avg) +
              " (target <= 1.05)\n";
      // Shortest average path among the seven.
      std::string best;
      double best_len = 1e300;
      for (const auto& n : planning::plannerNames()) {
        const Summary* s = find(summaries, sc, n);
        if (s && s->successes == s->trials && s->length_avg < best_len) {
          best_len = s->length_avg;
          best = n;
        }
      }
      if (!best.empty()) md += "- Shortest average path of the seven (among those that always succeed): " + best + " (" + num("%.3f", best_len) + " m)\n";
    }
    if (!no_random && !random_counts.empty()) {
      md += "\n## Scaling: median time [s] from " + std::to_string(random_counts.front()) + " to " + std::to_string(random_counts.back()) +
            " obstacles (random worlds, same clutter)\n\n| planner |";
      for (auto n : random_counts) md += " " + std::to_string(n) + " |";
      md += " growth (last / first) | success |\n|---|";
      for (std::size_t i = 0; i < random_counts.size(); ++i) md += "---|";
      md += "---|---|\n";
      for (const auto& p : planners) {
        if (isAnytime(p)) continue;
        md += "| " + p + " |";
        const Summary* first = nullptr;
        const Summary* last = nullptr;
        std::size_t ok = 0, all = 0;
        for (auto n : random_counts) {
          const Summary* s = find(summaries, "random-" + std::to_string(n), p);
          md += s ? " " + num("%.4f", s->t_median) + " |" : " – |";
          if (s) {
            if (!first) first = s;
            last = s;
            ok += s->successes;
            all += s->trials;
          }
        }
        md += (first && last && first->t_median > 0 ? " " + num("%.2f", last->t_median / first->t_median) + "x |" : " – |") + " " +
              std::to_string(ok) + "/" + std::to_string(all) + " |\n";
      }
    }
    // Moving AI: every problem of a .3dscen together, per planner.
    {
      std::map<std::string, std::vector<const TrialRecord*>> by;  // "<map>|<planner>"
      std::vector<std::string> order;
      for (const auto& r : records) {
        const auto hash = r.scenario.find('#');
        if (hash == std::string::npos) continue;
        const std::string key = r.scenario.substr(0, hash) + "|" + r.planner;
        if (!by.count(key)) order.push_back(key);
        by[key].push_back(&r);
      }
      std::string current;
      for (const auto& key : order) {
        const std::string map = key.substr(0, key.find('|'));
        if (map != current) {
          current = map;
          md += "\n## " + std::string(map.rfind("voxel-", 0) == 0 ? "Generated " : "Moving AI ") + map +
                ": all problems\n\n| planner | success | success within 1 s | median time s | max time s | mean length / optimal |\n|---|---|---|---|---|---|\n";
        }
        const auto& g = by[key];
        std::vector<double> times;
        std::size_t ok = 0, fast = 0;
        double ratio = 0.0;
        for (const TrialRecord* r : g) {
          times.push_back(r->seconds);
          if (r->success && r->optimal > 0.0) {
            ++ok;
            fast += r->seconds <= 1.0;
            ratio += r->length / r->optimal;
          }
        }
        std::sort(times.begin(), times.end());
        md += "| " + key.substr(key.find('|') + 1) + " | " + std::to_string(ok) + "/" + std::to_string(g.size()) + " | " +
              std::to_string(fast) + "/" + std::to_string(g.size()) + " | " +
              num("%.4f", times[times.size() / 2]) + " | " + num("%.4f", times.back()) + " | " +
              (ok ? num("%.3f", ratio / static_cast<double>(ok)) : std::string("–")) + " |\n";
      }
    }
    md += "\n## All tables\n";
    md = summaryMarkdown(summaries, md);

    writeFileAtomically(std::filesystem::path(out_dir) / "trials.csv", trialsCsv(records));
    writeFileAtomically(std::filesystem::path(out_dir) / "summary.csv", summaryCsv(summaries));
    writeFileAtomically(std::filesystem::path(out_dir) / "summary.md", md);
    for (const auto& s : scenarios)
      if (s.kind == "spec") {
        const auto png = chartPng(summaries, s.name);
        writeFileAtomically(std::filesystem::path(out_dir) / (s.name + ".png"),
                            std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
      }
    std::printf("%s\n", md.c_str());

    // The smoke test's assertions: every planner ran on every scenario, and every returned path
    // passed the independent check.
    int bad = 0;
    for (const auto& r : records)
      if (r.status == "error") {
        std::fprintf(stderr, "ERROR: %s %s seed %llu threw (message above)\n", r.scenario.c_str(), r.planner.c_str(),
                     static_cast<unsigned long long>(r.seed));
        ++bad;
      }
    for (const auto& r : records)
      if (!r.collision_free) {
        std::fprintf(stderr, "COLLISION: %s %s seed %llu: clearance %.4f below the safety radius\n", r.scenario.c_str(),
                     r.planner.c_str(), static_cast<unsigned long long>(r.seed), r.clearance);
        ++bad;
      }
    std::size_t expected = 0;
    for (std::size_t i = 0; i < scenarios.size(); ++i)
      for (const auto& p : planners) {
        const std::string label = isAnytime(p) ? p + budget_label : p;
        const bool wanted = !(scenarios[i].kind == "random" && isAnytime(p));
        if (!wanted) continue;
        ++expected;
        if (!find(summaries, scenarios[i].name, label)) {
          std::fprintf(stderr, "MISSING: %s never ran on %s\n", label.c_str(), scenarios[i].name.c_str());
          ++bad;
        }
      }
    std::fprintf(stderr, "gapf-bench: %zu planner x scenario cells, %d problem(s); wrote %s/\n", expected, bad, out_dir.c_str());
    return bad == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gapf-bench: %s\n", e.what());
    return 2;
  }
}
