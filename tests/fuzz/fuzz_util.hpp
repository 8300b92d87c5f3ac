#pragma once
// Shared by the libFuzzer targets: the readers under test take file paths (as gapf does), so each
// input goes to a per-process temporary file first (in /dev/shm when there is one: no disk I/O).
#include "gapf/common/log.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace gapf::fuzz {

inline std::filesystem::path inputFile(const uint8_t* data, size_t size, const std::string& ext) {
  static const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                                                     : std::filesystem::temp_directory_path();
  const std::filesystem::path p = dir / ("gapf-fuzz-" + std::to_string(::getpid()) + ext);
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

// The input, as a file named *ext, through read(file). Exceptions are a reader's documented
// answer to bad input; the fuzzer looks for crashes, hangs and sanitizer reports.
template <class Read>
int readAsFile(const uint8_t* data, size_t size, const std::string& ext, Read&& read) {
  const auto file = inputFile(data, size, ext);
  try {
    read(file);
  } catch (const std::exception&) {
  }
  return 0;
}

inline std::string_view text(const uint8_t* data, size_t size) { return {reinterpret_cast<const char*>(data), size}; }

}  // namespace gapf::fuzz

// Readers warn about what they skip; at millions of inputs the log would be the run.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gapf::log::setLevel(gapf::log::Level::Off);
  return 0;
}
