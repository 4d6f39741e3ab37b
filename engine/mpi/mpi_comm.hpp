// The engine's Comm (engine/core/comm.hpp) on MPI's world communicator, and the MPI session a
// program holds while it uses it. MPI is started with MPI_THREAD_FUNNELED: within a rank only the
// master thread of an OpenMP team calls it (Simulation's halo exchange).
#pragma once

#include <optional>

#include "engine/core/comm.hpp"

namespace quicksand {

class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);  // std::runtime_error if MPI cannot start as needed
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

class MpiComm final : public Comm {
 public:
  MpiComm();  // MPI_COMM_WORLD; needs an MpiSession
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  bool any(bool mine) const override;
  double max(double mine) const override;
  std::int64_t sum(std::int64_t mine) const override;
  std::vector<std::byte> all_gather(std::span<const std::byte> mine) const override;
  [[noreturn]] void abort(int code) const override;
  std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>& send,
                                               std::span<const std::size_t> expected) const override;

 private:
  int rank_ = 0, size_ = 1;
};

// MPI for a program a launcher may have started as one of several ranks (launched_ranks): started,
// and its world's Comm made, only then, so that a program run alone needs no MPI runtime.
class LaunchedRanks {
 public:
  LaunchedRanks(int* argc, char*** argv);
  const Comm* comm() const { return world_ ? &*world_ : nullptr; }  // null: one process

 private:
  std::optional<MpiSession> session_;
  std::optional<MpiComm> world_;
};

}  // namespace quicksand
