#include "trainer/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace rapl::io {
namespace fs = std::filesystem;

fs::path temp_sibling(const fs::path& given) {
  static std::atomic<unsigned> counter{0};
  // "out/" names the folder "out": its sibling, not a file inside it.
  const fs::path target = given.has_filename() ? given : given.parent_path();
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string name = ".";  // appended piecewise: GCC 12 warns (-Wrestrict) on "." + string here
  name += target.filename().string();
  name += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  name += target.extension().string();
  return parent / name;
}

void write_file_atomic(const fs::path& target, std::string_view bytes) {
  const fs::path tmp = temp_sibling(target);
  TempGuard guard(tmp);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(target.string() + ": cannot create temporary file: " +
                             std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(target.string() + ": write failed: " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    throw std::runtime_error(target.string() + ": flush failed: " + std::strerror(errno));
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) throw std::runtime_error(target.string() + ": cannot rename into place: " + ec.message());
  guard.release();
}

void commit_directory(const fs::path& temp_dir, const fs::path& target, bool replace) {
  std::error_code ec;
  if (fs::exists(target)) {
    if (!replace)
      throw std::runtime_error(target.string() + ": already exists (nothing was overwritten)");
    const fs::path aside = temp_sibling(target);
    fs::rename(target, aside, ec);
    if (ec) throw std::runtime_error(target.string() + ": cannot move old folder aside: " + ec.message());
    fs::rename(temp_dir, target, ec);
    if (ec) {
      std::error_code ignored;
      fs::rename(aside, target, ignored);  // put the user's folder back
      throw std::runtime_error(target.string() + ": cannot rename into place: " + ec.message());
    }
    fs::remove_all(aside, ec);
    return;
  }
  fs::rename(temp_dir, target, ec);
  if (ec) throw std::runtime_error(target.string() + ": cannot rename into place: " + ec.message());
}

TempGuard::~TempGuard() {
  if (path_.empty()) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace rapl::io
