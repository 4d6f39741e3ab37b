#include "gui/snapshot_prefetch.hpp"

#include <utility>

namespace quicksand::gui {

SnapshotPrefetch::SnapshotPrefetch() : worker_([this] { run(); }) {}

SnapshotPrefetch::~SnapshotPrefetch() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void SnapshotPrefetch::request(const std::filesystem::path& vtm) {
  {
    std::lock_guard lock(mutex_);
    if (reading_ || asked_ == vtm || (read_vtm_ == vtm && (result_ || error_))) return;
    asked_ = vtm;
    result_.reset();
    error_ = nullptr;
    read_vtm_.clear();
  }
  changed_.notify_all();
}

std::optional<render::SnapshotData> SnapshotPrefetch::take(const std::filesystem::path& vtm) {
  std::unique_lock lock(mutex_);
  const bool running = asked_ == vtm || (reading_ && read_vtm_ == vtm);
  if (!running && !(read_vtm_ == vtm && (result_ || error_))) return std::nullopt;
  changed_.wait(lock, [&] { return !reading_ && !asked_ && read_vtm_ == vtm; });
  read_vtm_.clear();
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return std::exchange(result_, std::nullopt);
}

void SnapshotPrefetch::run() {
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return stop_ || asked_.has_value(); });
    if (stop_) return;
    read_vtm_ = *asked_;
    asked_.reset();
    reading_ = true;
    const std::filesystem::path vtm = read_vtm_;
    lock.unlock();
    std::optional<render::SnapshotData> result;
    std::exception_ptr error;
    try {
      result = render::read_snapshot(vtm);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    result_ = std::move(result);
    error_ = error;
    reading_ = false;
    changed_.notify_all();
  }
}

}  // namespace quicksand::gui
