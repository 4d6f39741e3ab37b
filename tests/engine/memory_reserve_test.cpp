// The room a run keeps for its outputs (engine/io/memory_reserve.hpp): under an address-space limit
// it is what lets an allocation succeed, and it cannot be taken back while that allocation holds it.
#include "engine/io/memory_reserve.hpp"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cstdlib>
#include <fstream>
#include <new>
#include <string>

namespace quicksand {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

// A field of /proc/self/status in bytes ("VmSize", "VmRSS").
std::size_t status_bytes(const std::string& field) {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind(field + ":", 0) == 0) return std::stoul(line.substr(field.size() + 1)) * 1024;
  return 0;
}

void limit_address_space(std::size_t bytes) {
  const rlimit limit{bytes, bytes};
  if (setrlimit(RLIMIT_AS, &limit) != 0) std::exit(3);
}

bool can_map(std::size_t bytes) {
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return false;
  munmap(p, bytes);
  return true;
}

// In a child process (the limit stays there): exit 0 when every step held.
[[noreturn]] void room_under_a_limit() {
  MemoryReserve room(64 * kMiB);
  limit_address_space(status_bytes("VmSize") + 8 * kMiB);
  if (!room.held() || can_map(32 * kMiB)) std::exit(10);  // the limit holds
  room.release();
  void* used = mmap(nullptr, 32 * kMiB, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (used == MAP_FAILED) std::exit(11);  // the room is free for it
  if (room.take_back() || room.held()) std::exit(12);  // not while it is in use
  munmap(used, 32 * kMiB);
  if (!room.take_back() || !room.held()) std::exit(13);
  try {
    MemoryReserve more(64 * kMiB);
    std::exit(14);
  } catch (const std::bad_alloc&) {
  }
  std::exit(0);
}

TEST(MemoryReserve, IsTheRoomAnAllocationNeedsUnderAnAddressSpaceLimit) {
  EXPECT_EXIT(room_under_a_limit(), ::testing::ExitedWithCode(0), "");
}

TEST(MemoryReserve, CostsAddressSpaceNotMemory) {
  const std::size_t size = status_bytes("VmSize"), resident = status_bytes("VmRSS");
  MemoryReserve room(256 * kMiB);
  EXPECT_TRUE(room.held());
  EXPECT_EQ(room.bytes(), 256 * kMiB);
  EXPECT_GE(status_bytes("VmSize"), size + 256 * kMiB);
  EXPECT_LT(status_bytes("VmRSS"), resident + kMiB);
  room.release();
  EXPECT_LT(status_bytes("VmSize"), size + kMiB);
  MemoryReserve none(0);
  EXPECT_FALSE(none.held());
  EXPECT_TRUE(none.take_back());
}

}  // namespace
}  // namespace quicksand
