#include "harness/report/atomic_file.hpp"

#include <fstream>
#include <string>

#include "core/error.hpp"

namespace hilt::report {

namespace fs = std::filesystem;

void write_atomically(const fs::path& path, std::string_view text, std::string_view what) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec)
    throw Error("cannot create the " + std::string(what) + " directory " +
                path.parent_path().string() + ": " + ec.message());
  const fs::path tmp = fs::path(path.string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw Error("cannot write " + std::string(what) + " " + tmp.string());
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot rename " + std::string(what) + " " + tmp.string() + " to " + path.string());
  }
}

}  // namespace hilt::report
