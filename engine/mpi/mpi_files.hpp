// The files the ranks of a distributed run write together (hdf5::Collective): parallel HDF5's
// MPI-IO on MPI's world communicator, where HDF5 is its parallel build (the ParaView route's);
// elsewhere none, and the first rank writes them alone.
#pragma once

#include <memory>

#include "engine/core/comm.hpp"

namespace quicksand {

namespace hdf5 {
struct Collective;
}

class MpiFiles {
 public:
  explicit MpiFiles(const Comm& ranks);  // needs an MpiSession
  ~MpiFiles();
  MpiFiles(const MpiFiles&) = delete;
  MpiFiles& operator=(const MpiFiles&) = delete;
  const hdf5::Collective* collective() const { return collective_.get(); }  // null: not parallel HDF5

 private:
  std::unique_ptr<hdf5::Collective> collective_;
};

}  // namespace quicksand
