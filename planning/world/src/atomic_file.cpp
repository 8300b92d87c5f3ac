#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gapf {
namespace fs = std::filesystem;

bool OutputError::usage() const {
  if (forced_usage_) return true;
  switch (errno_) {
    case ENOTDIR: case EEXIST: case EISDIR: case EACCES: case EPERM: case EROFS: case ENAMETOOLONG: case ENOENT: case ELOOP:
      return true;
    default:
      return false;
  }
}

namespace {

fs::path temporaryBeside(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  auto name = "." + path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
              std::to_string(counter.fetch_add(1));
  return path.parent_path() / name;
}

[[noreturn]] void fail(const std::string& what, const fs::path& path, int err) {
  throw OutputError("cannot " + what + " " + path.string() + ": " + std::strerror(err), err);
}

void ensureParent(const fs::path& path) {
  if (path.has_parent_path()) createDirectories(path.parent_path());
}

void commit(const fs::path& tmp, const fs::path& path) {
  // An existing directory under the final name: std::rename would fail with a reason about the
  // directory's content (ENOTEMPTY) or none at all; name it.
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    fs::remove(tmp, ec);
    fail("write", path, EISDIR);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;  // before the cleanup can overwrite it
    fs::remove(tmp, ec);
    fail("move output into place at", path, err);
  }
}

bool deviceError(int err) { return err == ENOSPC || err == EDQUOT || err == EFBIG || err == EIO; }

}  // namespace

void createDirectories(const fs::path& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail("create directory", dir, ec.value());
  if (!fs::is_directory(dir, ec)) fail("create directory", dir, ENOTDIR);
}

namespace {

constexpr int kMaxSymlinks = 40;  // Linux's own limit (ELOOP)

// `-` and the names of inherited descriptors: the descriptor, else -1.
int inheritedDescriptor(const fs::path& p) {
  const std::string s = p.lexically_normal().string();
  if (s == "/dev/stdout") return 1;
  if (s == "/dev/stderr") return 2;
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"),
                                   "/proc/" + std::to_string(::getpid()) + "/fd/"}) {
    if (s.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = s.substr(prefix.size());
    if (rest.empty() || rest.size() > 9 || rest.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stoi(rest);
  }
  return -1;
}

void writeAll(const OutputTarget& target, const fs::path& shown, std::string_view data) {
  int fd = target.fd;
  const bool own = fd < 0;
  if (fd == 1) std::fflush(stdout);  // what gapf printed before comes first
  if (fd == 2) std::fflush(stderr);
  if (own) {
    // No O_TRUNC or O_CREAT: a device or FIFO is written into, never created or emptied.
    fd = ::open(target.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) fail("write", shown, errno);
  }
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      if (own) ::close(fd);
      fail("write", shown, err);
    }
    done += static_cast<size_t>(n);
  }
  if (own && ::close(fd) != 0) fail("write", shown, errno);
}

void atomicVia(const fs::path& path, const std::function<void(const fs::path& tmp)>& writer) {
  ensureParent(path);
  const fs::path tmp = temporaryBeside(path);
  try {
    errno = 0;
    writer(tmp);
  } catch (const OutputError&) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  } catch (const std::exception& e) {
    const int err = errno;
    std::error_code ec;
    fs::remove(tmp, ec);
    if (deviceError(err)) throw OutputError(std::string(e.what()) + " (" + path.string() + ": " + std::strerror(err) + ")", err);
    throw;
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  if (!fs::exists(tmp, ec)) throw std::runtime_error("writer produced no file for " + path.string());
  commit(tmp, path);
}

void writeStreamTo(std::ostream& out, const fs::path& shown, const std::function<void(std::ostream&)>& writer) {
  writer(out);
  out.flush();
  if (!out) fail("write", shown, errno != 0 ? errno : EIO);
}

}  // namespace

OutputTarget resolveOutput(const fs::path& path) {
  if (path == "-") return {OutputTarget::Kind::Stream, path, 1};
  fs::path p = path;
  for (int links = 0;; ++links) {
    if (const int fd = inheritedDescriptor(p); fd >= 0) return {OutputTarget::Kind::Stream, p, fd};
    struct stat st {};
    // A new name (or one under a missing folder, which the atomic writer creates or reports).
    if (::lstat(p.c_str(), &st) != 0) return {OutputTarget::Kind::Atomic, p, -1};
    if (S_ISLNK(st.st_mode)) {
      if (links >= kMaxSymlinks) fail("follow the symlinks of", path, ELOOP);
      std::error_code ec;
      const fs::path to = fs::read_symlink(p, ec);
      if (ec) fail("read the symlink", p, ec.value());
      p = to.is_absolute() ? to : p.parent_path() / to;
      continue;
    }
    if (S_ISREG(st.st_mode)) return {OutputTarget::Kind::Atomic, p, -1};
    if (S_ISDIR(st.st_mode)) fail("write", path, EISDIR);
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode)) return {OutputTarget::Kind::Stream, p, -1};
    throw OutputError("cannot write " + path.string() + ": it is a block device or special file, not an output file",
                      EINVAL, true);
  }
}

void refuseOutputOverInput(const fs::path& output, std::initializer_list<fs::path> inputs, std::string_view option) {
  OutputTarget t;
  try {
    t = resolveOutput(output);
  } catch (const OutputError&) {
    return;  // the writer reports it
  }
  struct stat so {};
  if ((t.fd >= 0 ? ::fstat(t.fd, &so) : ::stat(t.path.c_str(), &so)) != 0 || !S_ISREG(so.st_mode)) return;
  for (const fs::path& in : inputs) {
    struct stat si {};
    if (in.empty() || ::stat(in.c_str(), &si) != 0) continue;
    if (si.st_dev == so.st_dev && si.st_ino == so.st_ino)
      throw InputError(std::string(option) + " " + output.string() + " is the same file as the input " + in.string() +
                       ": refusing to overwrite an input (choose another output)");
  }
}

void writeFileAtomicallyVia(const fs::path& path, const std::function<void(const fs::path& tmp)>& writer) {
  const OutputTarget target = resolveOutput(path);
  if (target.kind == OutputTarget::Kind::Atomic) return atomicVia(target.path, writer);
  // A writer that needs a named file, into a stream: a private temporary file, then copied.
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path(ec);
  const fs::path tmp = (ec ? fs::path(".") : dir) / temporaryBeside(fs::path("gapf-stream")).filename();
  try {
    errno = 0;
    writer(tmp);
    const std::string data = readFile(tmp);
    fs::remove(tmp, ec);
    writeAll(target, path, data);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& writer) {
  const OutputTarget target = resolveOutput(path);
  if (target.kind == OutputTarget::Kind::Stream) {
    std::ostringstream buffer;  // rendered whole first: a writer that throws writes nothing
    writeStreamTo(buffer, path, writer);
    writeAll(target, path, buffer.str());
    return;
  }
  atomicVia(target.path, [&](const fs::path& tmp) {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("write", path, errno != 0 ? errno : EIO);
    writeStreamTo(out, path, writer);
    out.close();
    if (!out) fail("write", path, errno != 0 ? errno : EIO);
  });
}

void writeFileAtomically(const fs::path& path, std::string_view contents) {
  const OutputTarget target = resolveOutput(path);
  if (target.kind == OutputTarget::Kind::Stream) return writeAll(target, path, contents);
  writeFileAtomically(target.path, [&](std::ostream& out) {
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  });
}

std::string readFile(const fs::path& path) {
  // A folder opens as a stream of nothing on Linux: say what it is, not "unexpected end of input".
  std::error_code dir_ec;
  if (fs::is_directory(path, dir_ec)) throw InputError("cannot open " + path.string() + ": " + std::strerror(EISDIR) + " (a folder, not a file)");
  std::ifstream in(path, std::ios::binary);
  // An input the user named: missing or unreadable is theirs to fix (exit 2). The text stays
  // "cannot open <path>: <reason>", which callers prefix with what the file was.
  if (!in) throw InputError("cannot open " + path.string() + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string readFile(const fs::path& path, const std::string& what) {
  try {
    return readFile(path);
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
}

}  // namespace gapf
