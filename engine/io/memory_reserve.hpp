// Address space held back so that a run can still write its files when its memory runs out: HDF5
// 1.10 (SIGSEGV in H5Fcreate) and VTK (abort in vtkCellArray) crash, rather than fail, when an
// allocation fails inside them. The room is mapped without access and without commit: it costs
// no memory, only room under an address-space limit (ulimit -v, RLIMIT_AS), the limit under which
// allocations fail instead of the process being killed (a cgroup's limit kills: nothing to do).
#pragma once

#include <cstddef>

namespace quicksand {

class MemoryReserve {
 public:
  MemoryReserve() = default;  // holds none
  // Holds `bytes` (rounded up to pages); std::bad_alloc when the address space has no such room.
  explicit MemoryReserve(std::size_t bytes);
  ~MemoryReserve();
  MemoryReserve(MemoryReserve&& other) noexcept;
  MemoryReserve& operator=(MemoryReserve&& other) noexcept;
  MemoryReserve(const MemoryReserve&) = delete;
  MemoryReserve& operator=(const MemoryReserve&) = delete;

  std::size_t bytes() const { return bytes_; }
  bool held() const { return room_ != nullptr; }
  // Gives the room to the allocations that follow.
  void release();
  // Holds it again; false when the address space no longer has it (memory is short).
  bool take_back();

 private:
  std::size_t bytes_ = 0;
  void* room_ = nullptr;
};

}  // namespace quicksand
