#pragma once
// Where gapf finds its bundled data when the user names none: the default detector model of
// `gapf run` and `gapf detect`. One function, so a source checkout, an installed prefix
// (cmake --install, relocatable) and the .deb (/usr) resolve the same way (README "Install").
#include <filesystem>
#include <string>
#include <vector>

namespace gapf::pipeline {

// The bundled model's file name, in models/ of the source tree and <prefix>/share/gapf/models.
inline constexpr const char* kBundledModel = "gapf-yolov8n.onnx";

// The places tried for the default model, in order:
//   1. models/gapf-yolov8n.onnx relative to the working directory (a source checkout; kept
//      relative, so path.json names it exactly as `--model models/gapf-yolov8n.onnx` would);
//   2. <executable's folder>/../share/gapf/models/ (an installed prefix, wherever it was moved);
//   3. the data folder configured at build time (CMAKE_INSTALL_FULL_DATADIR/gapf/models/);
//   4. models/ of the source tree the binary was built from (absolute), so that a build-tree
//      binary finds the model from any working directory.
std::vector<std::filesystem::path> defaultModelCandidates(const std::filesystem::path& executable);

// `model_option` when it is not empty (the user's --model, checked later by the detector);
// otherwise the first of `candidates` that is a regular file. Throws InputError (field --model)
// naming every candidate when none is.
std::string resolveModel(const std::string& model_option, const std::vector<std::filesystem::path>& candidates);
// The same with defaultModelCandidates() of the running executable (/proc/self/exe).
std::string resolveModel(const std::string& model_option);

}  // namespace gapf::pipeline
