#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gapf {
namespace fs = std::filesystem;

bool OutputError::usage() const {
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

void writeFileAtomicallyVia(const fs::path& path,
                            const std::function<void(const fs::path& tmp)>& writer) {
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

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& writer) {
  writeFileAtomicallyVia(path, [&](const fs::path& tmp) {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("write", path, errno != 0 ? errno : EIO);
    writer(out);
    out.flush();
    if (!out) fail("write", path, errno != 0 ? errno : EIO);
    out.close();
    if (!out) fail("write", path, errno != 0 ? errno : EIO);
  });
}

void writeFileAtomically(const fs::path& path, std::string_view contents) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  });
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  // An input the user named: missing or unreadable is theirs to fix (exit 2). The text stays
  // "cannot open <path>: <reason>", which callers prefix with what the file was.
  if (!in) throw InputError("cannot open " + path.string() + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace gapf
