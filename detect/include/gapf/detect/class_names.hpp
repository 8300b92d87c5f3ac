#pragma once
// Class names of a model: ultralytics writes them into the ONNX metadata_props key "names" as a
// Python dict literal, e.g. "{0: 'tree', 1: 'pole'}"; a names file has one name per line.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gapf::detect {

// Parses a Python dict literal {int: 'str', ...} (single- or double-quoted strings with Python
// escapes; keys may also be quoted, so a JSON object works too) or a list literal ['a', 'b'].
// Returns names indexed by class id; ids missing from a dict become "class<i>". Throws InputError
// naming `source` and the character offset on malformed input.
std::vector<std::string> parseNamesLiteral(std::string_view text, std::string_view source);

// One name per line (line i = class i); trailing blank lines ignored, a blank line before the last
// name is an error. Throws InputError naming the file and line.
std::vector<std::string> readNamesFile(const std::filesystem::path& path);

}  // namespace gapf::detect
