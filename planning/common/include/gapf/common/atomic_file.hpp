#pragma once
// Atomic output: every file gapf writes goes to a temporary file in the same directory and is
// renamed over the destination only once complete, so a crash or kill -9 never leaves a
// half-written output behind.
//
// One error path for writes: every failure throws OutputError, whose message names the file and
// the OS reason (strerror of the errno of the failing call, saved before any cleanup), and whose
// usage() tells a path the user can fix (under a regular file, an existing directory, no
// permission, read-only: gapf exits 2) from a failing device (disk full, quota, I/O error: gapf
// exits 4). The temporary file is removed on every failure.
#include <filesystem>
#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gapf {

class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& what, int os_errno) : std::runtime_error(what), errno_(os_errno) {}
  int osErrno() const { return errno_; }
  // True for errors of the chosen path (ENOTDIR, EEXIST, EISDIR, EACCES, EPERM, EROFS,
  // ENAMETOOLONG, ENOENT, ELOOP); false for the device's (ENOSPC, EDQUOT, EFBIG, EIO, ...).
  bool usage() const;

 private:
  int errno_;
};

// Writes `contents` to `path` atomically (creating parent directories). Throws OutputError with
// the path and the OS reason in the message on failure.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Same, for writers that stream (e.g. a library that writes to an std::ostream).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& writer);

// Same, for writers that can only write to a named file (e.g. OctoMap's writeBinary). When the
// writer throws and errno then holds a device error (ENOSPC, EDQUOT, EFBIG, EIO), the exception
// becomes an OutputError with that reason; any other exception passes through unchanged.
void writeFileAtomicallyVia(const std::filesystem::path& path,
                            const std::function<void(const std::filesystem::path& tmp)>& writer);

// Creates `dir` and its parents; throws OutputError naming the directory and the OS reason.
void createDirectories(const std::filesystem::path& dir);

// Reads a whole file; throws gapf::InputError naming the path if it cannot.
std::string readFile(const std::filesystem::path& path);

}  // namespace gapf
