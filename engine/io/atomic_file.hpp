// Files the user reads are written under a temporary name and renamed: a reader (or a crash)
// never leaves half a file in place of a good one.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

namespace quicksand {

inline void write_atomically(const std::filesystem::path& path,
                             const std::function<void(std::ostream&)>& body) {
  const std::filesystem::path temporary = path.string() + ".partial";
  try {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw std::runtime_error(temporary.string() + ": cannot create the file");
    body(out);
    out.close();
    if (!out) throw std::runtime_error(temporary.string() + ": cannot write the file (disk full?)");
  } catch (...) {
    std::error_code ignored;  // the half-written file goes; `path` stays as it was
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace quicksand
