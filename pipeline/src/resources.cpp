#include "gapf/pipeline/resources.hpp"

#include "gapf/common/input_error.hpp"
#include "gapf/common/log.hpp"

#include <system_error>

#ifndef GAPF_INSTALL_FULL_DATADIR  // set by pipeline/CMakeLists.txt for this file
#define GAPF_INSTALL_FULL_DATADIR "/usr/local/share"
#endif
#ifndef GAPF_SOURCE_MODELS_DIR  // set by pipeline/CMakeLists.txt for this file
#define GAPF_SOURCE_MODELS_DIR ""
#endif

namespace gapf::pipeline {

namespace fs = std::filesystem;

std::vector<fs::path> defaultModelCandidates(const fs::path& executable) {
  std::vector<fs::path> out;
  out.push_back(fs::path("models") / kBundledModel);
  if (!executable.empty())
    out.push_back((executable.parent_path() / ".." / "share" / "gapf" / "models" / kBundledModel).lexically_normal());
  const fs::path configured = fs::path(GAPF_INSTALL_FULL_DATADIR) / "gapf" / "models" / kBundledModel;
  if (out.back() != configured) out.push_back(configured);
  // A binary of the build tree, run from any folder: the checkout it was built from.
  if (const fs::path source = GAPF_SOURCE_MODELS_DIR; !source.empty()) out.push_back(source / kBundledModel);
  return out;
}

std::string resolveModel(const std::string& model_option, const std::vector<fs::path>& candidates) {
  if (!model_option.empty()) return model_option;
  std::string tried;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) {
      log::info("model: {} (the bundled one; --model overrides)", c.string());
      return c.string();
    }
    tried += (tried.empty() ? "" : ", ") + c.string();
  }
  throw InputError("not given, and the bundled " + std::string(kBundledModel) + " is in none of: " + tried,
                   {"--model", 0, ""});
}

std::string resolveModel(const std::string& model_option) {
  if (!model_option.empty()) return model_option;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);  // empty when /proc is not mounted
  return resolveModel(model_option, defaultModelCandidates(ec ? fs::path() : exe));
}

}  // namespace gapf::pipeline
