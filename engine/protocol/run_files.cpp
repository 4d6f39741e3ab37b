#include "engine/protocol/run_files.hpp"

#include <malloc.h>

#include <algorithm>
#include <iomanip>
#include <new>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/io/atomic_file.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/hdf5_file.hpp"

namespace quicksand {
namespace {

std::string megabytes(std::size_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20); }

MemoryReserve held_room(std::size_t bytes) {
  try {
    return MemoryReserve(bytes);
  } catch (const std::bad_alloc&) {
    throw std::runtime_error("cannot keep " + megabytes(bytes) + " MB of address space free for writing the run's "
                             "files (the room its checkpoints and snapshots need once memory runs out): its "
                             "address space is limited (ulimit -v) to about what the run holds already");
  }
}

}  // namespace

void write_grains_csv(const std::filesystem::path& path, const Grains& g) {
  std::vector<std::size_t> by_id(g.size());
  std::iota(by_id.begin(), by_id.end(), 0);
  std::sort(by_id.begin(), by_id.end(), [&](auto a, auto b) { return g.id[a] < g.id[b]; });
  write_atomically(path, [&](std::ostream& out) {
    out << "id,x,y,z,radius,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz,fixed\n" << std::setprecision(17);
    for (std::size_t i : by_id) {
      out << g.id[i];
      for (const Vec3* v : {&g.position[i]}) out << ',' << v->x << ',' << v->y << ',' << v->z;
      out << ',' << g.radius[i];
      for (const Vec3* v : {&g.velocity[i], &g.angular_velocity[i], &g.force[i], &g.torque[i]})
        out << ',' << v->x << ',' << v->y << ',' << v->z;
      out << ',' << (g.fixed(i) ? 1 : 0) << '\n';
    }
  });
}

RunFiles::RunFiles(const std::filesystem::path& dir, const StageOutputs& hooks, std::optional<SeriesResume> resume,
                   std::size_t room, bool writes, const hdf5::Collective* collective)
    : dir_(dir), hooks_(hooks), writes_(writes), collective_(collective), room_(held_room(room)) {
  if (resume) checkpoint_step_ = resume->step;
  if (!writes) return;
  std::filesystem::create_directories(dir);
  series_.emplace(dir, resume);  // throws before the run starts: nothing is computed yet
}

bool RunFiles::take_room_back() {
  if (room_.take_back()) return true;
  malloc_trim(0);  // what the outputs freed, kept in the allocator's pools, back to the system
  return room_.take_back();
}

std::string RunFiles::room_text() const {
  return "the " + megabytes(room_.bytes()) + " MB of address space the run keeps for writing its files";
}

template <class Write>
bool RunFiles::guarded(const std::string& what, Write write) {
  try {
    write();
    return true;
  } catch (const hdf5::LoneFailure&) {
    throw;  // not a file that could not be written: the ranks' collective write is out of step
  } catch (const std::exception& e) {
    if (failure_.empty()) failure_ = what + " could not be written (" + e.what() + ")";
    return false;
  }
}

void RunFiles::resume_snapshots(const Simulation& s, double time, bool due, const SnapshotPiece& piece) {
  if (!hooks_.resume || (!writes_ && !piece.ranks)) return;
  bool kept = false;
  if (writes_) guarded("the snapshots", [&] { kept = hooks_.resume(time, due); });
  if (piece.ranks) kept = piece.ranks->any(kept);  // the first rank's
  if (due && !kept) snapshot(s, piece);
}

void RunFiles::row(const SeriesRow& row) {
  if (!writes_ || series_failed_) return;
  const auto step = static_cast<std::int64_t>(row[0]);
  series_failed_ = !guarded("the series row of step " + std::to_string(step), [&] { series_->write(row); });
}

void RunFiles::snapshot(const Simulation& s, const SnapshotPiece& piece) {
  if ((!writes_ && !piece.ranks) || !hooks_.snapshot || s.step == snapped_ || snapshot_failed_) return;
  snapped_ = s.step;
  snapshot_failed_ = !guarded("the snapshot of step " + std::to_string(s.step), [&] { hooks_.snapshot(s, piece); });
}

void RunFiles::checkpoint(const SavedState& saved) { write_checkpoint_file(saved, nullptr); }

void RunFiles::checkpoint_part(const SavedState& part) {
  if (!collective_) throw std::logic_error("RunFiles::checkpoint_part: the ranks do not write the checkpoint together");
  const CheckpointRows rows = rows_of(*collective_->ranks, part);
  write_checkpoint_file(part, &rows);
}

void RunFiles::write_checkpoint_file(const SavedState& saved, const CheckpointRows* rows) {
  // A continuation from here would lack the row that failed (on the first rank, which writes the
  // rows: the ranks that write the checkpoint with it learn of it).
  if (collective_ ? collective_->ranks->any(series_failed_) : series_failed_) return;
  if (!writes_ && !collective_) {
    checkpoint_step_ = saved.step;
    return;
  }
  if (guarded("the checkpoint of step " + std::to_string(saved.step),
              [&] { write_checkpoint(checkpoint_path().string(), saved, collective_, rows); }))
    checkpoint_step_ = saved.step;
  if (writes_) guarded("series.h5", [&] { series_->save_h5(); });
}

void RunFiles::grains(const Grains& g) {
  if (writes_) guarded("grains.csv", [&] { write_grains_csv(dir_ / "grains.csv", g); });
}

}  // namespace quicksand
