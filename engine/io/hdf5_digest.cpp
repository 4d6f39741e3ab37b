#include "engine/io/hdf5_digest.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <vector>

#include "engine/io/hdf5_file.hpp"

namespace quicksand::hdf5 {
namespace {

// FNV-1a: each step is a bijection of the state for a given byte, so any single changed byte
// changes the result.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 0x100000001b3ULL;
  }
  void add(const std::string& s) { add(s.data(), s.size() + 1); }  // with its terminator
  void add(std::uint64_t v) { add(&v, sizeof v); }
};

// The bytes of an attribute or a dataset in the native form of its type, with their count.
// false when they cannot be read, or when the file stores fewer bytes than its dimensions claim
// (a corrupted extent must not make us allocate it).
template <class Read>
bool add_values(Fnv1a& f, hid_t stored_type, hid_t space, hsize_t stored_bytes, Read read) {
  Handle type(H5Tget_native_type(stored_type, H5T_DIR_ASCEND), H5Tclose);
  const hssize_t points = H5Sget_simple_extent_npoints(space);
  if (!type.ok() || points < 0) return false;
  const std::size_t size = H5Tget_size(type);
  if (size == 0 || static_cast<hsize_t>(points) * H5Tget_size(stored_type) != stored_bytes) return false;
  std::vector<unsigned char> bytes(static_cast<std::size_t>(points) * size);
  if (points > 0 && read(type.operator hid_t(), bytes.data()) < 0) return false;
  f.add(static_cast<std::uint64_t>(points));
  f.add(static_cast<std::uint64_t>(size));
  f.add(bytes.data(), bytes.size());
  return true;
}

struct AttributeWalk {
  Fnv1a* f;
  bool ok = true;
};

herr_t add_attribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  auto& walk = *static_cast<AttributeWalk*>(data);
  if (std::strcmp(name, kDigestAttribute) == 0) return 0;
  Handle a(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a), H5Tclose);
  Handle space(H5Aget_space(a), H5Sclose);
  walk.f->add(std::string(name));
  if (!a.ok() || !type.ok() || !space.ok() ||
      !add_values(*walk.f, type, space, H5Aget_storage_size(a),
                  [&](hid_t mem, void* out) { return H5Aread(a, mem, out); }))
    walk.ok = false;
  return walk.ok ? 0 : -1;
}

// The digest of one object's attributes (but `digest`) and, for a dataset, its values.
bool object_digest(hid_t object, std::uint64_t& digest) {
  Fnv1a f;
  AttributeWalk walk{&f};
  hsize_t index = 0;
  if (H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, add_attribute, &walk) < 0 || !walk.ok)
    return false;
  if (H5Iget_type(object) == H5I_DATASET) {
    Handle type(H5Dget_type(object), H5Tclose);
    Handle space(H5Dget_space(object), H5Sclose);
    f.add(std::string("data"));
    if (!type.ok() || !space.ok() ||
        !add_values(f, type, space, H5Dget_storage_size(object), [&](hid_t mem, void* out) {
          return H5Dread(object, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out);
        }))
      return false;
  }
  digest = f.h;
  return true;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

// The root ("/") and every object below it, in name order.
std::vector<std::string> object_names(hid_t file) {
  std::vector<std::string> names{"/"};
  H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_name, &names);
  return names;
}

}  // namespace

bool seal(hid_t file) {
  for (const std::string& name : object_names(file)) {
    Handle object(H5Oopen(file, name.c_str(), H5P_DEFAULT), H5Oclose);
    std::uint64_t digest = 0;
    if (!object.ok() || !object_digest(object, digest)) return false;
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate2(object, kDigestAttribute, H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT),
             H5Aclose);
    if (!a.ok() || H5Awrite(a, H5T_NATIVE_UINT64, &digest) < 0) return false;
  }
  return true;
}

std::string first_mismatch(hid_t file, std::string& why) {
  for (const std::string& name : object_names(file)) {
    Handle object(H5Oopen(file, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.ok()) {
      why = "cannot be opened";
      return name;
    }
    if (H5Aexists(object, kDigestAttribute) <= 0) {
      why = "has no digest";
      return name;
    }
    std::uint64_t stored = 0, actual = 0;
    Handle a(H5Aopen(object, kDigestAttribute, H5P_DEFAULT), H5Aclose);
    if (!a.ok() || H5Aread(a, H5T_NATIVE_UINT64, &stored) < 0) {
      why = "has an unreadable digest";
      return name;
    }
    if (!object_digest(object, actual)) {
      why = "cannot be read";
      return name;
    }
    if (actual != stored) {
      why = "does not match its digest";
      return name;
    }
  }
  return "";
}

bool sync_to_disk(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

}  // namespace quicksand::hdf5
