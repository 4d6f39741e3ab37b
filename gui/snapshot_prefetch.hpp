// The viewer's background reader: one thread, for the window's life, that reads the snapshot asked
// for next (the one after the snapshot shown), so that playing forward does not wait for the
// disk. One thread, not one per read: each new thread would get its own malloc arena, and the
// resident memory would creep up read by read.
#pragma once

#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "render/run_reader.hpp"

namespace quicksand::gui {

class SnapshotPrefetch {
 public:
  SnapshotPrefetch();
  ~SnapshotPrefetch();
  SnapshotPrefetch(const SnapshotPrefetch&) = delete;
  SnapshotPrefetch& operator=(const SnapshotPrefetch&) = delete;

  // Starts reading `vtm` unless a read is running (a jump elsewhere does not wait for it) or it
  // is read already.
  void request(const std::filesystem::path& vtm);
  // The snapshot of `vtm`, waiting while its read runs; none when it was not asked for. A read
  // that failed throws here, as a read in the foreground would.
  std::optional<render::SnapshotData> take(const std::filesystem::path& vtm);

 private:
  void run();

  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<std::filesystem::path> asked_;  // asked for, not read yet
  bool reading_ = false;
  std::filesystem::path read_vtm_;              // what result_ or error_ hold
  std::optional<render::SnapshotData> result_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread worker_;  // last: it starts once the rest is built
};

}  // namespace quicksand::gui
