// pcc_lab base: file names and paths from untrusted callers (ROS service requests, launch args).
#pragma once
#include <string>
#include <vector>

namespace pcc {

/// A plain file name for results (a test name): letters, digits, '.', '_' and '-', at most 100 characters,
/// not starting with '.'; InputError naming `what` otherwise (no '/', no '..', no absolute path).
void check_file_name(const std::string& name, const std::string& what);

/// `path` resolved against `dir` (a relative path lies under it), made absolute and normal (symbolic links
/// of the existing part followed); InputError naming `what` unless the result lies inside one of `dirs`
/// (the first is the base of relative paths). Returns the resolved path.
std::string path_inside(const std::vector<std::string>& dirs, const std::string& path, const std::string& what);

}  // namespace pcc
