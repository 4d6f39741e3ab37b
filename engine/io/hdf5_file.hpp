// Small typed access to HDF5 files through the C API (what checkpoints and series.h5 need):
// handles that close themselves, and readers and writers whose every failure throws `Error`
// naming the file and the object. `Error::kHint` ends a reader's messages.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "engine/io/hdf5_digest.hpp"
#include "engine/core/comm.hpp"
#include "engine/core/vec3.hpp"

namespace quicksand::hdf5 {

// A file the ranks of a distributed run write together (MPI-IO through parallel HDF5): every rank
// makes every object alike (HDF5's metadata calls are collective) and writes its part of each
// dataset's rows (`Writer::dataset`): the rows it holds (RowPart), or an even share of a dataset
// every rank holds whole. Made by engine/mpi, which owns the two property lists; null where one
// process writes the file alone.
struct Collective {
  hid_t access;    // file access: MPI-IO on the ranks' communicator
  hid_t transfer;  // dataset transfer: collective
  const Comm* ranks;
};

// Owns an HDF5 handle; every call that fails throws with the file and the object's name.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }
  void release() { id_ = -1; }  // left open: a collective close that the other ranks would not join

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Object creation properties without the modification times HDF5 records by default: the same
// content makes the same bytes (a continued run's files equal the uninterrupted run's).
inline hid_t untimed(hid_t property_class) {
  const hid_t p = H5Pcreate(property_class);
  if (p >= 0) H5Pset_obj_track_times(p, false);
  return p;
}

// "group/name" is attribute `name` of `group`; a plain name is an attribute of the file.
struct AttributePath {
  std::string object, attribute;
  explicit AttributePath(const std::string& name) {
    const auto slash = name.find_last_of('/');
    object = slash == std::string::npos ? "." : name.substr(0, slash);
    attribute = slash == std::string::npos ? name : name.substr(slash + 1);
  }
};

// Dataset creation: untimed, its space allocated at creation and never filled, as parallel HDF5
// allocates it; so one process and any number of ranks lay the file out alike, byte for byte.
inline hid_t dataset_properties() {
  const hid_t p = untimed(H5P_DATASET_CREATE);
  if (p >= 0 &&
      (H5Pset_alloc_time(p, H5D_ALLOC_TIME_EARLY) < 0 || H5Pset_fill_time(p, H5D_FILL_TIME_NEVER) < 0)) {
    H5Pclose(p);
    return -1;
  }
  return p;
}

// A failure one rank met alone inside the ranks' collective write (out of memory between two
// objects): the others wait for it in HDF5's next collective call, so the job must end (the run
// loop ends it as any error one rank meets alone inside a step; the previous file stays).
class LoneFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The rows [first, first + count) of a dataset of `total` rows.
struct RowPart {
  hsize_t first = 0, count = 0, total = 0;
};

template <class Error>
struct Writer {
  const std::string& path;
  hid_t file;
  hid_t transfer = H5P_DEFAULT;
  // Writing together; of a dataset every rank holds whole this rank writes rows
  // [n * rank / K, n * (rank + 1) / K).
  const Comm* ranks = nullptr;
  bool failed_together = false;

  void fail(const std::string& what) const {
    throw Error(path + ": cannot write '" + what + "'");
  }
  // Each object's success, agreed on ranks: every rank fails at the same object, so that none
  // waits in a collective call for another.
  void done(bool ok, const std::string& what) {
    if (ranks ? !ranks->any(!ok) : ok) return;
    failed_together = true;
    fail(what);
  }
  // `data`: the whole dataset, row-major; this process writes its share of the rows.
  void dataset(const std::string& name, hid_t type, const void* data, hsize_t rows, hsize_t cols) {
    const hsize_t rank = ranks ? ranks->rank() : 0, size = ranks ? ranks->size() : 1;
    const hsize_t first = rows * rank / size;
    const auto* bytes =
        static_cast<const unsigned char*>(data) + first * std::max<hsize_t>(cols, 1) * H5Tget_size(type);
    dataset(name, type, bytes, {first, rows * (rank + 1) / size - first, rows}, cols);
  }
  // `data`: rows [part.first, part.first + part.count) of a dataset of part.total rows, which this
  // process writes (the ranks' parts together cover it).
  void dataset(const std::string& name, hid_t type, const void* data, RowPart part, hsize_t cols) {
    const hsize_t dims[2] = {part.total, cols};
    Handle space(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose);
    const Handle properties(dataset_properties(), H5Pclose);
    Handle set(H5Dcreate2(file, name.c_str(), type, space, H5P_DEFAULT, properties, H5P_DEFAULT),
               H5Dclose);
    const bool created = set.ok() && properties.ok();
    done(part.total == 0 ? created : write_rows(created, set, space, type, data, part, cols), name);
  }
  // Every rank calls it, whether its dataset was `created` or not: the agreement below is a collective.
  bool write_rows(bool created, hid_t set, hid_t space, hid_t type, const void* data, RowPart part, hsize_t cols) {
    const hsize_t start[2] = {part.first, 0}, extent[2] = {part.count, cols};
    Handle memory(H5Screate_simple(cols ? 2 : 1, extent, nullptr), H5Sclose);
    const bool selected = part.count
                              ? H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, extent, nullptr) >= 0
                              : H5Sselect_none(space) >= 0 && H5Sselect_none(memory) >= 0;
    // H5Dwrite is collective: every rank calls it or none does (a rank that could not make the
    // dataset or select its rows must not leave the others waiting in it).
    const bool ready = created && memory.ok() && selected && H5Sselect_valid(space) > 0;  // within the dataset
    if (ranks ? ranks->any(!ready) : !ready) return false;
    return H5Dwrite(set, type, memory, space, transfer, data) >= 0;
  }
  // With `part`, `v` holds its rows only (part->count of them).
  void vec3s(const std::string& name, const std::vector<Vec3>& v, const RowPart* part = nullptr) {
    vector_rows(name, H5T_NATIVE_DOUBLE, v, part, 3);
  }
  void doubles(const std::string& name, const std::vector<double>& v, const RowPart* part = nullptr) {
    vector_rows(name, H5T_NATIVE_DOUBLE, v, part, 0);
  }
  void ints(const std::string& name, const std::vector<std::int64_t>& v, const RowPart* part = nullptr) {
    vector_rows(name, H5T_NATIVE_INT64, v, part, 0);
  }
  template <class T>
  void vector_rows(const std::string& name, hid_t type, const std::vector<T>& v, const RowPart* part, hsize_t cols) {
    if (!part) return dataset(name, type, v.data(), v.size(), cols);
    if (v.size() != part->count) throw std::logic_error(name + ": " + std::to_string(v.size()) + " rows, expected " +
                                                        std::to_string(part->count));
    dataset(name, type, v.data(), *part, cols);
  }
  void group(const std::string& name) {
    const Handle properties(untimed(H5P_GROUP_CREATE), H5Pclose);
    Handle g(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, properties, H5P_DEFAULT), H5Gclose);
    done(g.ok(), name);
  }
  void attribute(const std::string& name, double v) { scalar_attribute(name, H5T_NATIVE_DOUBLE, &v); }
  void attribute(const std::string& name, std::int64_t v) { scalar_attribute(name, H5T_NATIVE_INT64, &v); }
  void attribute(const std::string& name, const std::string& v) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type, std::max<std::size_t>(v.size(), 1));
    scalar_attribute(name, type, v.empty() ? "" : v.data());
  }
  void scalar_attribute(const std::string& name, hid_t type, const void* v) {
    const AttributePath at(name);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate_by_name(file, at.object.c_str(), at.attribute.c_str(), type, space,
                               H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Aclose);
    done(a.ok() && H5Awrite(a, type, v) >= 0, name);
  }
};

template <class Error>
struct Reader {
  const std::string& path;
  hid_t file;

  [[noreturn]] void fail(const std::string& what, const std::string& expected) const {
    throw Error(path + ": '" + what + "': expected " + expected + Error::kHint);
  }
  // Refuses a file any of whose objects no longer matches the digest it was written with.
  void verify_digests() const {
    std::string why;
    const std::string object = first_mismatch(file, why);
    if (!object.empty())
      throw Error(path + ": '" + object + "' " + why + ": the file changed after it was written " +
                  "(corrupt); nothing of it is read");
  }
  // Reads a dataset of `rows` x `cols` (cols 0: one-dimensional); rows < 0 takes what is there.
  template <class T>
  std::vector<T> dataset(const std::string& name, hid_t type, long long rows, hsize_t cols,
                         std::size_t per_row) {
    if (!has_dataset(name)) fail(name, "a dataset");
    Handle set(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    Handle space(H5Dget_space(set), H5Sclose);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank != (cols ? 2 : 1)) fail(name, cols ? "a two-dimensional dataset" : "a one-dimensional dataset");
    H5Sget_simple_extent_dims(space, dims, nullptr);
    if ((cols && dims[1] != cols) || (rows >= 0 && dims[0] != static_cast<hsize_t>(rows)))
      fail(name, std::to_string(rows) + " rows of " + std::to_string(cols ? cols : 1) + " values");
    std::vector<T> out(dims[0] * per_row);
    if (dims[0] && H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail(name, "readable values");
    return out;
  }
  std::vector<Vec3> vec3s(const std::string& name, long long rows) {
    return dataset<Vec3>(name, H5T_NATIVE_DOUBLE, rows, 3, 1);
  }
  std::vector<double> doubles(const std::string& name, long long rows) {
    return dataset<double>(name, H5T_NATIVE_DOUBLE, rows, 0, 1);
  }
  std::vector<std::int64_t> ints(const std::string& name, long long rows) {
    return dataset<std::int64_t>(name, H5T_NATIVE_INT64, rows, 0, 1);
  }
  bool has_dataset(const std::string& name) const { return H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0; }
  bool has_attribute(const std::string& name) const {
    const AttributePath at(name);
    return H5Aexists_by_name(file, at.object.c_str(), at.attribute.c_str(), H5P_DEFAULT) > 0;
  }
  hid_t open_attribute(const std::string& name) const {
    if (!has_attribute(name)) fail(name, "an attribute");
    const AttributePath at(name);
    return H5Aopen_by_name(file, at.object.c_str(), at.attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  }
  template <class T>
  T scalar(const std::string& name, hid_t type) {
    Handle a(open_attribute(name), H5Aclose);
    T v{};
    if (H5Aread(a, type, &v) < 0) fail(name, "a number");
    return v;
  }
  double number(const std::string& name) { return scalar<double>(name, H5T_NATIVE_DOUBLE); }
  std::int64_t integer(const std::string& name) { return scalar<std::int64_t>(name, H5T_NATIVE_INT64); }
  std::string text(const std::string& name) {
    Handle a(open_attribute(name), H5Aclose);
    Handle type(H5Aget_type(a), H5Tclose);
    if (H5Tget_class(type) != H5T_STRING) fail(name, "a string");
    std::string v(H5Tget_size(type), '\0');
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, v.size());
    if (H5Aread(a, mem, v.data()) < 0) fail(name, "a string");
    while (!v.empty() && v.back() == '\0') v.pop_back();
    return v;
  }
};

// Quiet, and without HDF5's own close of its files at exit: a file whose last flush failed (a
// full disk) stays half-closed in the library (HDF5 1.10), and that close crashed the process after
// it had stopped cleanly (reliability.full_disk). Every file here is closed by its Handle. The
// first HDF5 call of the process comes through here, as H5dont_atexit needs.
inline void silence_hdf5() {
  static const bool no_atexit = H5dont_atexit() >= 0;
  (void)no_atexit;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// Writes an HDF5 file so that no reader or crash sees half of it and a later change is detected:
// `body(writer)` fills path.partial, every object gets its digest (seal), the data reach the disk,
// and the file is renamed to `path`. Every failure throws Error naming the file. With `collective`
// the ranks write the file together (each object's success agreed: Writer::done), and the first
// alone reopens it to seal it and renames it (the seal reads the whole file back); every rank
// learns whether all of it succeeded, and throws if not. The file's bytes are the same either
// way. A failure one rank meets alone between two objects throws LoneFailure there.
template <class Error, class Body>
void write_sealed(const std::string& path, Body body, const Collective* collective = nullptr) {
  silence_hdf5();
  const std::string temporary = path + ".partial";
  const bool first = !collective || collective->ranks->rank() == 0;
  // Whether a failure happened on any rank: none may go on to a collective call without the others.
  const auto anywhere = [&](bool failed) { return collective ? collective->ranks->any(failed) : failed; };
  std::string failure;
  try {
    const Handle properties(untimed(H5P_FILE_CREATE), H5Pclose);
    Handle file(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, properties, collective ? collective->access : H5P_DEFAULT),
                H5Fclose);
    if (anywhere(!file.ok())) {
      if (collective) file.release();  // a rank whose create failed would not join its close
      throw Error(temporary + ": cannot create the file");
    }
    Writer<Error> w{path, file, collective ? collective->transfer : H5P_DEFAULT,
                    collective ? collective->ranks : nullptr};
    try {
      body(w);
      w.done(H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0, "file");
    } catch (const std::exception& e) {
      if (!collective || w.failed_together) throw;
      file.release();
      throw LoneFailure(path + ": " + e.what() + " (met by this rank alone, inside the ranks' collective write)");
    }
  } catch (const LoneFailure&) {
    throw;
  } catch (const std::exception& e) {
    failure = e.what();
  }
  bool renamed = false;
  if (failure.empty() && first) {
    try {
      Handle file(H5Fopen(temporary.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
      if (!file.ok() || !seal(file)) failure = path + ": cannot write 'digest'";
      else if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) failure = path + ": cannot write 'file'";
    } catch (const std::exception& e) {  // out of memory reading the file back
      failure = path + ": cannot write 'digest' (" + e.what() + ")";
    }
    std::error_code ec;
    if (failure.empty() && !sync_to_disk(temporary)) failure = temporary + ": cannot write the file to the disk";
    if (failure.empty()) std::filesystem::rename(temporary, path, ec);
    if (ec) failure = path + ": cannot rename " + temporary + " to it: " + ec.message();
    renamed = failure.empty();
  }
  if (first && !renamed) {
    std::error_code ignored;  // the half-written file goes (it may fill a disk); `path` stays as it was
    std::filesystem::remove(temporary, ignored);
  }
  if (anywhere(!failure.empty()))
    throw Error(failure.empty() ? path + ": the first rank could not seal or rename it" : failure);
}

}  // namespace quicksand::hdf5
