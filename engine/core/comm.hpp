// The ranks of a distributed run as the engine sees them: the few collective operations a step and
// its reductions need, with no MPI here (engine/mpi implements it; one process has no Comm at all).
// Every rank calls each operation in the same order, as MPI's collectives require.
#pragma once

#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace quicksand {

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual bool any(bool mine) const = 0;
  virtual double max(double mine) const = 0;
  virtual std::int64_t sum(std::int64_t mine) const = 0;
  // Every rank's bytes, concatenated in rank order, on every rank.
  virtual std::vector<std::byte> all_gather(std::span<const std::byte> mine) const = 0;
  // Ends every rank's process with `code`: for an error one rank met alone, which would leave the
  // others waiting in a collective.
  [[noreturn]] virtual void abort(int code) const = 0;
  // send[r] goes to rank r; returns what each rank sent to this one (by rank). `expected`, when
  // given, holds those sizes in bytes (known to both sides: the ghosts' motion), which saves
  // telling them.
  virtual std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>& send,
                                                       std::span<const std::size_t> expected = {}) const = 0;
};

// How many ranks a launcher (mpirun, srun) started this process as one of: 1 when it was not
// launched so (read from the launcher's environment; no MPI call, so a build without MPI can tell).
inline int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* value = std::getenv(name)) return std::max(1, std::atoi(value));
  return 1;
}

// A vector of trivially copyable values as bytes, and back.
template <class T>
std::span<const std::byte> as_bytes_of(const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::as_bytes(std::span<const T>(v));
}

template <class T>
std::vector<T> values_of(std::span<const std::byte> bytes) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<T> out(bytes.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

// Every rank's values, concatenated in rank order.
template <class T>
std::vector<T> all_gather(const Comm& comm, const std::vector<T>& mine) {
  const std::vector<std::byte> all = comm.all_gather(as_bytes_of(mine));
  return values_of<T>(all);
}

}  // namespace quicksand
