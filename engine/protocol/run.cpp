#include "engine/protocol/run.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include "engine/protocol/triaxial.hpp"

namespace quicksand {

namespace fs = std::filesystem;

namespace {

// The pid the holder wrote, or empty.
std::string holder_of(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  std::string pid(text, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid;
}

}  // namespace

RunDirectoryLock::RunDirectoryLock(const fs::path& dir) : dir_(dir) {
  std::error_code made;
  made_dir_ = !fs::exists(dir, made);
  made_lock_ = !fs::exists(dir / "run.lock", made);
  fs::create_directories(dir, made);
  if (made)
    throw RunDirectoryError(dir.string() + ": cannot make the run directory (" + made.message() +
                            "); expected a folder this user can write");
  const fs::path file = dir / "run.lock";
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw RunDirectoryError(file.string() + ": cannot open the run directory's lock (" +
                            std::strerror(errno) + "); expected a folder this user can write");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::string pid = holder_of(fd_);
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK)
      throw RunDirectoryError(file.string() + ": cannot lock the run directory (" +
                              std::strerror(error) + ")");
    throw RunDirectoryError(
        dir.string() + " is being written by another quicksand process" +
        (pid.empty() ? std::string() : " (pid " + pid + ")") +
        ": expected one run per directory at a time; wait for it, stop it, or choose "
        "another output directory");
  }
  // The pid only words a later refusal; the lock holds without it.
  const std::string pid = std::to_string(::getpid()) + "\n";
  const bool written = ::ftruncate(fd_, 0) == 0 &&
                       ::pwrite(fd_, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
  (void)written;
}

// A run refused before it wrote anything (a scene too large for the memory) leaves no trace: the
// lock it made, and the directory it made, go. The lock goes while it is still held, so that a run
// starting meanwhile locks either this file (and is refused) or a new one.
RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ < 0) return;
  std::error_code ignored;
  const bool only_the_lock = std::distance(fs::directory_iterator(dir_, ignored), fs::directory_iterator()) == 1;
  if (made_lock_ && only_the_lock) {
    fs::remove(dir_ / "run.lock", ignored);
    if (made_dir_) fs::remove(dir_, ignored);
  }
  ::close(fd_);
}

RunResult run(const Scene& scene, const RunOptions& options, const std::optional<fs::path>& from,
              std::ostream& log) {
  if (from && !scene.triaxial)
    throw std::invalid_argument("run: a compressed sample to shear needs a triaxial scene");
  // The first rank writes the directory (RunFiles): it alone holds the lock.
  std::optional<RunDirectoryLock> lock;
  on_every_rank(options.ranks, [&] {
    if (!options.ranks || options.ranks->rank() == 0) lock.emplace(options.out_dir);
  });
  return scene.triaxial ? run_triaxial(scene, options, from, log) : run_scene(scene, options, log);
}

}  // namespace quicksand
