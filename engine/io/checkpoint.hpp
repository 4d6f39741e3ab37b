// Checkpoints: a SavedState in HDF5 (checkpoint.h5), written under a temporary name, synced to the
// disk and renamed so a reader never sees half a file. Every object carries a digest of its
// content (hdf5_digest.hpp): reading refuses a file that changed after it was written, then checks
// every dataset's shape and values and names what is wrong.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

#include "engine/core/comm.hpp"
#include "engine/core/saved_state.hpp"

namespace quicksand {

namespace hdf5 {
struct Collective;
}

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  static constexpr const char* kHint = " (not a complete Quicksand checkpoint?)";
};

// 2: walls/reference_length; 3: the boundary layer; 4: digests and the stage's origin.
inline constexpr int kCheckpointVersion = 4;

// Where a rank's grains and springs lie in the whole sample's: its own grains are rows [first,
// first + their count) of `grains` total rows, the springs of the pairs whose first grain it owns
// rows of `springs` the same way.
struct CheckpointRows {
  struct Range {
    std::size_t first = 0, total = 0;
  };
  Range grains, springs;
};
// A collective: where each rank's `part` lies, the ranks' parts following each other in rank order.
CheckpointRows rows_of(const Comm& ranks, const SavedState& part);

// With `collective` every rank of a distributed run calls it, and they write the file together
// (hdf5_file.hpp): the same bytes as one process writes. Each rank's `saved` is the whole state,
// or with `rows` the whole state but for its own grains and springs, which fill those rows.
void write_checkpoint(const std::string& path, const SavedState& saved, const hdf5::Collective* collective = nullptr,
                      const CheckpointRows* rows = nullptr);
SavedState read_checkpoint(const std::string& path);

}  // namespace quicksand
