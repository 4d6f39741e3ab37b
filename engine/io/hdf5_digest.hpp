// Integrity of the HDF5 files a run writes (checkpoint.h5, series.h5): every object (the root,
// each group and dataset) carries an attribute `digest`, a 64-bit FNV-1a hash of its other
// attributes and its data. A byte that changes after writing changes the object's digest, and
// the reader refuses the file naming that object instead of continuing another simulation.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>

namespace quicksand::hdf5 {

inline constexpr const char* kDigestAttribute = "digest";

// Stores each object's digest in the open file (after everything else is written).
// Returns false when an object could not be read back or its digest not written.
bool seal(hid_t file);

// The first object whose stored digest is missing or differs from its content ("" when every
// object matches); `why` says which.
std::string first_mismatch(hid_t file, std::string& why);

// Writes the file's data to the disk (fsync), so a renamed file survives a power loss.
bool sync_to_disk(const std::string& path);

}  // namespace quicksand::hdf5
