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

/// The package's shared files (config/, data/, launch/, rviz/, scripts/), found at run time, never a path
/// compiled in: $PCC_LAB_SHARE if set; else <prefix>/share/pcc_lab beside the loaded libpcc_core.so
/// (<prefix>/lib), which is the install space, or the devel space where the build links config/ and data/;
/// else each ROS_PACKAGE_PATH entry that holds pcc_lab's package.xml (a source checkout). A candidate counts
/// when it holds config/schema.yaml. '' if none does.
std::string share_dir();
/// share_dir() + "/" + relative ('' if share_dir() is '').
std::string share_file(const std::string& relative);

}  // namespace pcc
