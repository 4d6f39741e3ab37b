// Checkpoints: a Snapshot in HDF5 (checkpoint.h5), written under a temporary name and renamed so
// a reader never sees half a file. Reading checks every dataset and names what is wrong.
#pragma once

#include <stdexcept>
#include <string>

#include "engine/snapshot.hpp"

namespace quicksand {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  static constexpr const char* kHint = " (not a complete Quicksand checkpoint?)";
};

inline constexpr int kCheckpointVersion = 3;  // 2: walls/reference_length; 3: the boundary layer

void write_checkpoint(const std::string& path, const Snapshot& snap);
Snapshot read_checkpoint(const std::string& path);

}  // namespace quicksand
