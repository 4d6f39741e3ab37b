#include "engine/mpi/mpi_files.hpp"

#include <hdf5.h>
#include <mpi.h>

#include <stdexcept>

#include "engine/io/hdf5_file.hpp"

namespace quicksand {

MpiFiles::MpiFiles([[maybe_unused]] const Comm& ranks) {
#ifdef H5_HAVE_PARALLEL
  hdf5::silence_hdf5();
  const hid_t access = H5Pcreate(H5P_FILE_ACCESS), transfer = H5Pcreate(H5P_DATASET_XFER);
  if (access < 0 || transfer < 0 || H5Pset_fapl_mpio(access, MPI_COMM_WORLD, MPI_INFO_NULL) < 0 ||
      H5Pset_dxpl_mpio(transfer, H5FD_MPIO_COLLECTIVE) < 0) {
    if (access >= 0) H5Pclose(access);
    if (transfer >= 0) H5Pclose(transfer);
    throw std::runtime_error("parallel HDF5: cannot set up MPI-IO for the ranks' checkpoints");
  }
  collective_ = std::make_unique<hdf5::Collective>(hdf5::Collective{access, transfer, &ranks});
#endif
}

MpiFiles::~MpiFiles() {
  if (!collective_) return;
  H5Pclose(collective_->access);
  H5Pclose(collective_->transfer);
}

}  // namespace quicksand
