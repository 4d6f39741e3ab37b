// Checkpoints are verified on read (engine/io/hdf5_digest.hpp): a file changed after it was written
// is refused, naming the object, and never read as another state. Every object's digest covers
// its attributes and data; the same state always gives the same bytes (no timestamps).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/checkpoint.hpp"
#include "engine/io/hdf5_file.hpp"
#include "engine/protocol/runner.hpp"
#include "engine/scene/scene.hpp"

using namespace quicksand;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("quicksand-integrity-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A wet checkpoint (60 grains squeezed for 200 steps: springs, walls, servo, pore mesh), 30 kB.
fs::path wet_checkpoint(const fs::path& dir) {
  const Scene scene = parse_scene(
      "seed = 3\n[grains]\ncount = 60\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.3\n"
      "[material]\nrolling_stiffness = 0.12\n[walls]\nall = { control = \"servo\", stress = 5.0e3 }\n"
      "[run]\nsteps = 200\n[pore_water]\nkw = 10e6\ncells_per_part = 10\n",
      (dir / "scene.toml").string());
  RunOptions o;
  o.out_dir = dir / "run";
  std::ostringstream log;
  EXPECT_EQ(run_scene(scene, o, log).outcome, RunOutcome::completed) << log.str();
  return o.out_dir / "checkpoint.h5";
}

}  // namespace

TEST(CheckpointIntegrity, TheSameStateGivesTheSameBytes) {
  const fs::path dir = scratch("same");
  const fs::path original = wet_checkpoint(dir);
  const SavedState saved = read_checkpoint(original.string());
  ASSERT_TRUE(saved.pore_water);
  write_checkpoint((dir / "again.h5").string(), saved);
  EXPECT_EQ(bytes_of(dir / "again.h5"), bytes_of(original));
  fs::remove_all(dir);
}

// 400 seeded single-byte changes anywhere in the file: each is refused with CheckpointError, or
// (a byte HDF5 never reads: padding, free space) reads the very state of the intact file, which
// written again gives the intact file's bytes. None may read as another state.
TEST(CheckpointIntegrity, AChangedByteIsRefusedOrChangesNothing) {
  const fs::path dir = scratch("flip");
  const fs::path original = wet_checkpoint(dir);
  const std::string intact = bytes_of(original);
  std::mt19937_64 rng(20261219);
  std::uniform_int_distribution<std::size_t> where(0, intact.size() - 1);
  std::uniform_int_distribution<int> value(1, 255);
  int refused = 0, unchanged = 0;
  std::vector<std::size_t> read_otherwise;
  const fs::path copy = dir / "changed.h5", rewritten = dir / "rewritten.h5";
  for (int k = 0; k < 400; ++k) {
    std::string bytes = intact;
    const std::size_t at = where(rng);
    bytes[at] = static_cast<char>(bytes[at] ^ value(rng));
    write_bytes(copy, bytes);
    try {
      write_checkpoint(rewritten.string(), read_checkpoint(copy.string()));
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(copy.string()), std::string::npos) << e.what();
      ++refused;
      continue;
    }
    if (bytes_of(rewritten) == intact) ++unchanged;
    else read_otherwise.push_back(at);
  }
  EXPECT_TRUE(read_otherwise.empty()) << read_otherwise.size() << " changed files read as another "
                                      << "state, the first with byte " << read_otherwise.front() << " changed";
  EXPECT_GT(refused, 200);  // most bytes are data or metadata that HDF5 reads
  RecordProperty("refused", refused);
  RecordProperty("unchanged", unchanged);
  fs::remove_all(dir);
}

TEST(CheckpointIntegrity, AFileCutShortIsRefused) {
  const fs::path dir = scratch("cut");
  const fs::path original = wet_checkpoint(dir);
  const std::string intact = bytes_of(original);
  for (int k = 0; k < 20; ++k) {
    const fs::path copy = dir / "cut.h5";
    write_bytes(copy, intact.substr(0, intact.size() * k / 20));
    EXPECT_THROW(read_checkpoint(copy.string()), CheckpointError) << "cut to " << k << "/20 of its size";
  }
  fs::remove_all(dir);
}

// A well-formed HDF5 file whose values were changed after writing (a tool, a bad copy): refused,
// naming the dataset.
TEST(CheckpointIntegrity, AChangedValueIsRefusedNamingTheDataset) {
  const fs::path dir = scratch("value");
  const fs::path original = wet_checkpoint(dir);
  {
    hdf5::Handle file(H5Fopen(original.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    hdf5::Handle set(H5Dopen2(file, "grains/position", H5P_DEFAULT), H5Dclose);
    std::vector<double> x(60 * 3);
    ASSERT_GE(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data()), 0);
    x[7] *= 1.0 + 1e-12;
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data()), 0);
  }
  try {
    read_checkpoint(original.string());
    FAIL() << "a changed position was read";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("'grains/position' does not match its digest"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}
