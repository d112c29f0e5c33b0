// pcc_lab base: version and provenance (version.hpp). PCC_LAB_VERSION comes from package.xml and
// PCC_LAB_GIT_COMMIT from the build (CMakeLists.txt: cmake/git_commit.cmake runs at every build).
#include "pcc_lab/base/version.hpp"

#include <unistd.h>

#include <ctime>

#include "git_commit.hpp"  // generated in the build tree

#ifndef PCC_LAB_VERSION
#define PCC_LAB_VERSION "unknown"
#endif

namespace pcc {

const char* version() { return PCC_LAB_VERSION; }
const char* git_commit() { return PCC_LAB_GIT_COMMIT; }

namespace {
std::string& cmdline() {
  static std::string s;
  return s;
}
}  // namespace

void set_command_line(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) {
    if (k) s += ' ';
    const std::string a = argv[k] ? argv[k] : "";
    const bool plain = !a.empty() && a.find_first_of(" \t\"'\\$`") == std::string::npos;
    if (plain) {
      s += a;
    } else {  // quoted, so that the line reads back as the arguments it was
      s += '\'';
      for (char c : a) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
      s += '\'';
    }
  }
  cmdline() = s;
}

const std::string& command_line() { return cmdline(); }

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace pcc
