#include "engine/mpi/mpi_comm.hpp"

#include <mpi.h>

#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace quicksand {

namespace {

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

int count_of(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI: a message of " + std::to_string(bytes) + " bytes is over MPI's int count");
  return static_cast<int>(bytes);
}

// Displacements of consecutive blocks of the given sizes, and their total.
std::size_t offsets(const std::vector<int>& counts, std::vector<int>& displacements) {
  displacements.resize(counts.size());
  std::size_t total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    displacements[r] = count_of(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  count_of(total);
  return total;
}

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  // OpenMPI's shared-memory transport copies messages over its eager size (the ghosts' motion:
  // tens of kB a step) by a system call into the other process (CMA); through its shared segment
  // the 14000-grain step on 2 ranks took 1.39 s against 1.49 s (docs/scaling.md). A variable the
  // user set stays (one in an mca-params.conf does not: the environment wins).
  setenv("OMPI_MCA_btl_vader_single_copy_mechanism", "none", 0);
  // And a message up to 32 kB (its largest fragment) goes at once, without the rendezvous of one
  // over 4 kB: the 2000-grain step's ghosts (22 kB) on 2 ranks, 0.983 x the time (docs/scaling.md).
  setenv("OMPI_MCA_btl_vader_eager_limit", "32768", 0);
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: this MPI library gives no MPI_THREAD_FUNNELED support, which the engine's threads need");
  }
  // Errors come back as codes (check() turns them into exceptions) rather than aborting.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

LaunchedRanks::LaunchedRanks(int* argc, char*** argv) {
  if (launched_ranks() <= 1) return;
  session_.emplace(argc, argv);
  world_.emplace();
}

MpiComm::MpiComm() {
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
}

bool MpiComm::any(bool mine) const {
  int in = mine ? 1 : 0, out = 0;
  check(MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD), "MPI_Allreduce (or)");
  return out != 0;
}

double MpiComm::max(double mine) const {
  double out = 0.0;
  check(MPI_Allreduce(&mine, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce (max)");
  return out;
}

std::int64_t MpiComm::sum(std::int64_t mine) const {
  std::int64_t out = 0;
  check(MPI_Allreduce(&mine, &out, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce (sum)");
  return out;
}

void MpiComm::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] true if it did
}

std::vector<std::byte> MpiComm::all_gather(std::span<const std::byte> mine) const {
  const int count = count_of(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), displacements;
  check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather (counts)");
  std::vector<std::byte> all(offsets(counts, displacements));
  check(MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), displacements.data(), MPI_BYTE,
                       MPI_COMM_WORLD),
        "MPI_Allgatherv");
  return all;
}

std::vector<std::vector<std::byte>> MpiComm::exchange(const std::vector<std::vector<std::byte>>& send,
                                                      std::span<const std::size_t> expected) const {
  const auto n = static_cast<std::size_t>(size_);
  if (send.size() != n || !(expected.empty() || expected.size() == n))
    throw std::logic_error("MPI: exchange needs one buffer (and expected size) per rank (" + std::to_string(n) +
                           "), got " + std::to_string(send.size()) + " (" + std::to_string(expected.size()) + ")");
  std::vector<int> send_counts(n), receive_counts(n), send_at, receive_at;
  for (std::size_t r = 0; r < n; ++r) send_counts[r] = count_of(send[r].size());
  if (expected.empty())
    check(MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "MPI_Alltoall (counts)");
  else
    for (std::size_t r = 0; r < n; ++r) receive_counts[r] = count_of(expected[r]);
  std::vector<std::byte> out(offsets(send_counts, send_at)), in(offsets(receive_counts, receive_at));
  for (std::size_t r = 0; r < n; ++r)
    std::copy(send[r].begin(), send[r].end(), out.begin() + send_at[r]);
  check(MPI_Alltoallv(out.data(), send_counts.data(), send_at.data(), MPI_BYTE, in.data(), receive_counts.data(),
                      receive_at.data(), MPI_BYTE, MPI_COMM_WORLD),
        "MPI_Alltoallv");
  std::vector<std::vector<std::byte>> received(n);
  for (std::size_t r = 0; r < n; ++r)
    received[r].assign(in.begin() + receive_at[r], in.begin() + receive_at[r] + receive_counts[r]);
  return received;
}

}  // namespace quicksand
