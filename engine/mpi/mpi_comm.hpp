// The engine's Comm (engine/core/comm.hpp) on MPI's world communicator, and the MPI session a
// program holds while it uses it. MPI is started with MPI_THREAD_FUNNELED: within a rank only the
// master thread of an OpenMP team calls it (Simulation's halo exchange).
#pragma once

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
  std::vector<std::vector<std::byte>> exchange(const std::vector<std::vector<std::byte>>& send,
                                               std::span<const std::size_t> expected) const override;

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace quicksand
