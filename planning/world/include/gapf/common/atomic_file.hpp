#pragma once
// Atomic output: every file gapf writes goes to a temporary file in the same directory and is
// renamed over the destination only once complete, so a crash or kill -9 never leaves a
// half-written output behind.
//
// The output rule (README "Outputs"), applied to every path given to the writers below:
// - a regular file or a new name: temporary file + rename (atomic);
// - a symlink: followed (up to 40 links, else ELOOP) and the rule applied to its final target,
//   so a link to a regular file is replaced atomically at the target and the link stays;
// - `-`, /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: written to that file descriptor;
// - a character device or a FIFO (/dev/full, /dev/null, a named pipe): opened and written
//   through as a stream (never replaced by a regular file);
// - a directory or a block device: refused (OutputError, usage: exit 2).
// An output that is the same file as an input is refused by refuseOutputOverInput (exit 2).
//
// One error path for writes: every failure throws OutputError, whose message names the file and
// the OS reason (strerror of the errno of the failing call, saved before any cleanup), and whose
// usage() tells a path the user can fix (under a regular file, an existing directory, no
// permission, read-only: gapf exits 2) from a failing device (disk full, quota, I/O error: gapf
// exits 4). The temporary file is removed on every failure.
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gapf {

class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& what, int os_errno) : std::runtime_error(what), errno_(os_errno) {}
  // An error of the chosen path whatever the errno (e.g. a block device named as output).
  OutputError(const std::string& what, int os_errno, bool usage)
      : std::runtime_error(what), errno_(os_errno), forced_usage_(usage) {}
  int osErrno() const { return errno_; }
  // True for errors of the chosen path (ENOTDIR, EEXIST, EISDIR, EACCES, EPERM, EROFS,
  // ENAMETOOLONG, ENOENT, ELOOP); false for the device's (ENOSPC, EDQUOT, EFBIG, EIO, ...).
  bool usage() const;

 private:
  int errno_;
  bool forced_usage_ = false;
};

// Where the output rule sends `path`: written atomically at `path` (the symlinks followed), or
// streamed into a file descriptor (`fd` >= 0: an inherited one such as 1 for `-`) or into the
// device or FIFO at `path`.
struct OutputTarget {
  enum class Kind { Atomic, Stream } kind = Kind::Atomic;
  std::filesystem::path path;  // the file finally written (the target of every symlink)
  int fd = -1;                 // Stream into an inherited descriptor (`-`, /dev/stdout, /dev/fd/N)
};
// Throws OutputError (usage) for a symlink loop, a directory or a block device.
OutputTarget resolveOutput(const std::filesystem::path& path);

// Throws gapf::InputError (exit 2) when `output` (after the output rule's symlinks) is the same
// file as one of `inputs` (same device and inode): writing it would destroy the input.
// `option` names the output in the message ("--out").
void refuseOutputOverInput(const std::filesystem::path& output,
                           std::initializer_list<std::filesystem::path> inputs,
                           std::string_view option = "--out");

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
// The same, the error's text prefixed with what the file is ("camera file: cannot open ...").
std::string readFile(const std::filesystem::path& path, const std::string& what);

}  // namespace gapf
