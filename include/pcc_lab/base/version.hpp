// pcc_lab base: the program's version and the provenance written into every HDF5 file.
#pragma once
#include <string>

namespace pcc {

/// The package version: package.xml's <version>, the one source (read by CMakeLists.txt).
const char* version();
/// The git commit the library was built from ("unknown" outside a checkout; "+dirty" with local changes).
const char* git_commit();

/// Provenance of the files this process writes (HDF5 root attributes git_commit, created_utc,
/// command_line, host): the command line is set once by the program's main().
void set_command_line(int argc, char** argv);
const std::string& command_line();
std::string host_name();
/// Now, UTC, ISO 8601 (2026-12-17T06:40:00Z).
std::string utc_now();

}  // namespace pcc
