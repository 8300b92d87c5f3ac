#pragma once
// Shared by the pipeline export tests: fixture paths, scratch folders, running external programs.
#include "gapf_cli.hpp"

#include "gapf/pipeline/export.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace gapf::test {

inline std::filesystem::path pipelineData(const std::string& name) {
  return std::filesystem::path(GAPF_SOURCE_DIR) / "tests" / "pipeline" / "data" / name;
}

// The paper's Complex world planned by G-APF with post-processing off (dense IAPF steps, sub-goal
// stages, the IRRT tree) and with it on (the final path), both without a home point.
inline pipeline::PathDocument complexRaw() { return pipeline::loadPathDocument(pipelineData("paper-complex-raw.json")); }
inline pipeline::PathDocument complexFinal() {
  return pipeline::loadPathDocument(pipelineData("paper-complex-final.json"));
}

// A fresh folder per test under the build tree.
inline std::filesystem::path scratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(GAPF_BINARY_DIR) / "test-tmp" / "pipeline" /
                                    (std::string(info->test_suite_name()) + "." + info->name() + "." +
                                     std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs a shell command, stderr joined to stdout (gapf_cli.hpp).
using CommandResult = gapf::testing::CliResult;
inline CommandResult runCommand(const std::string& command) { return gapf::testing::runShell(command); }

// The full path of a program on PATH, or "".
inline std::string findProgram(const std::string& name) {
  const CommandResult r = runCommand("command -v " + name);
  if (r.exit_code != 0) return "";
  std::string path = r.output;
  while (!path.empty() && (path.back() == '\n' || path.back() == '\r')) path.pop_back();
  return path;
}

inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// The home point the tests use (an arbitrary field near Zurich; altitude AMSL-ish).
inline pipeline::GeoPoint testHome() { return {47.397742, 8.545594, 488.0}; }

}  // namespace gapf::test
