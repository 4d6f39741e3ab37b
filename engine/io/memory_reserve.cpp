#include "engine/io/memory_reserve.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <new>
#include <utility>

namespace quicksand {
namespace {

std::size_t whole_pages(std::size_t bytes) {
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return (bytes + page - 1) / page * page;
}

// PROT_NONE and MAP_NORESERVE: counted against RLIMIT_AS, never touched, never committed.
void* map(std::size_t bytes) {
  void* room = mmap(nullptr, bytes, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  return room == MAP_FAILED ? nullptr : room;
}

}  // namespace

MemoryReserve::MemoryReserve(std::size_t bytes) : bytes_(whole_pages(bytes)) {
  if (bytes_ > 0 && !take_back()) throw std::bad_alloc();
}

MemoryReserve::~MemoryReserve() { release(); }

MemoryReserve::MemoryReserve(MemoryReserve&& other) noexcept
    : bytes_(other.bytes_), room_(std::exchange(other.room_, nullptr)) {}

MemoryReserve& MemoryReserve::operator=(MemoryReserve&& other) noexcept {
  if (this != &other) {
    release();
    bytes_ = other.bytes_;
    room_ = std::exchange(other.room_, nullptr);
  }
  return *this;
}

void MemoryReserve::release() {
  if (room_) munmap(room_, bytes_);
  room_ = nullptr;
}

bool MemoryReserve::take_back() {
  if (!room_ && bytes_ > 0) room_ = map(bytes_);
  return room_ != nullptr || bytes_ == 0;
}

}  // namespace quicksand
