// pcc_lab base: paths from untrusted callers (paths.hpp).
#include "pcc_lab/base/paths.hpp"

#include <filesystem>

#include "pcc_lab/base/config.hpp"

namespace pcc {

namespace fs = std::filesystem;

void check_file_name(const std::string& name, const std::string& what) {
  bool ok = !name.empty() && name.size() <= 100 && name[0] != '.';
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-'))
      ok = false;
  if (!ok)
    throw InputError(what + " '" + name + "' is not a plain file name (letters, digits, '.', '_', '-'; at most 100 characters, not starting with '.')");
}

std::string path_inside(const std::vector<std::string>& dirs, const std::string& path, const std::string& what) {
  if (dirs.empty()) throw InputError(what + ": no directory is allowed");
  if (path.empty()) throw InputError(what + ": path is empty");
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(fs::absolute(dirs.front()), ec);
  const fs::path p = fs::weakly_canonical(fs::path(path).is_absolute() ? fs::path(path) : base / path, ec);
  if (ec) throw InputError(what + " '" + path + "': " + ec.message());
  std::string allowed;
  for (const auto& d : dirs) {
    const fs::path root = fs::weakly_canonical(fs::absolute(d), ec);
    if (ec) continue;
    allowed += (allowed.empty() ? "" : ", ") + root.string();
    auto r = p.lexically_relative(root);
    if (!r.empty() && *r.begin() != ".." && !r.is_absolute()) return p.string();
  }
  throw InputError(what + " '" + path + "' lies outside the lab's folders (" + allowed + ")");
}

}  // namespace pcc
