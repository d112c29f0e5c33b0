// pcc_lab core: HDF5 output/input with the HDF5 C API.
#include "pcc_lab/io/hdf5_io.hpp"
#include "pcc_lab/io/digest.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cstdio>
#include <cstring>
#include <cerrno>
#include <cmath>
#include <mutex>

#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <sstream>
#include <type_traits>
#include <stdexcept>

#include "pcc_lab/base/schema.hpp"
#include "pcc_lab/base/version.hpp"

namespace pcc {
namespace {

/// Open an HDF5 file to read; a FIFO, device or directory is refused before it is opened (opening a FIFO
/// blocks until a writer comes: issue 30).
/// The watches in flight, one per reading thread (the outermost of each), and the thread that ends the
/// process when one is past its deadline (ReadWatch, hdf5_io.hpp). Never destroyed: the watcher thread
/// may outlive the statics of main.
struct Watches {
  std::mutex m;
  std::condition_variable cv;
  std::map<std::thread::id, std::pair<std::string, std::chrono::steady_clock::time_point>> open;
  bool started = false;
};
Watches& watches() {
  static Watches* w = new Watches;
  return *w;
}
thread_local int watch_depth = 0;

[[noreturn]] void watch_expired(const std::string& path) {
  const std::string msg = "pcc_lab: error: '" + path +
                          "': the HDF5 library did not finish reading it in time: a corrupt HDF5 file (libhdf5 can "
                          "loop on a damaged heap); refused (PCC_LAB_READ_TIMEOUT_S sets the limit)\n";
  const ssize_t ignored = ::write(2, msg.data(), msg.size());
  (void)ignored;
  ::_exit(2);
}

void watch_loop() {
  Watches& w = watches();
  std::unique_lock<std::mutex> lk(w.m);
  for (;;) {
    if (w.open.empty()) {
      w.cv.wait(lk);
      continue;
    }
    auto first = w.open.begin();
    for (auto it = w.open.begin(); it != w.open.end(); ++it)
      if (it->second.second < first->second.second) first = it;
    const auto deadline = first->second.second;
    if (std::chrono::steady_clock::now() >= deadline) watch_expired(first->second.first);
    w.cv.wait_until(lk, deadline);
  }
}

// A fault inside libhdf5 while it parses a damaged file (a flipped byte in its metadata can send it through
// a wild pointer, issue 30) is that file's fault: the handler, armed only while a ReadWatch is open, says so
// and exits 2. Outside a read the default action (a core dump) stays.
std::atomic<int> g_reading{0};
char g_read_path[1024] = {0};

extern "C" void read_fault(int sig) {
  if (g_reading.load() > 0) {
    const char* a = "pcc_lab: error: '";
    const char* b = "': the HDF5 library faulted while reading it: a corrupt HDF5 file; refused\n";
    ssize_t ignored = ::write(2, a, std::strlen(a));
    ignored = ::write(2, g_read_path, std::strlen(g_read_path));
    ignored = ::write(2, b, std::strlen(b));
    (void)ignored;
    ::_exit(2);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void arm_read_fault_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = read_fault;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_NODEFER | SA_RESETHAND;
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE}) {
      struct sigaction old {};
      sigaction(sig, nullptr, &old);
      if (old.sa_handler == SIG_DFL) sigaction(sig, &sa, nullptr);  // never replace someone else's handler
    }
  });
}

double read_limit_seconds(const std::string& path) {
  double base = 60;
  if (const char* e = std::getenv("PCC_LAB_READ_TIMEOUT_S")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && std::isfinite(v) && v > 0) base = v;
  }
  struct stat st;
  const double mb = ::stat(path.c_str(), &st) == 0 ? static_cast<double>(st.st_size) / 1e6 : 0.0;
  return base + mb;
}
}  // namespace

void ReadWatch::begin(const std::string& path) {
  if (watch_depth++ > 0) return;  // the outer watch's deadline holds
  arm_read_fault_handler();
  std::snprintf(g_read_path, sizeof g_read_path, "%s", path.c_str());
  ++g_reading;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long long>(1000 * read_limit_seconds(path)));
  Watches& w = watches();
  std::lock_guard<std::mutex> lk(w.m);
  w.open[std::this_thread::get_id()] = {path, deadline};
  if (!w.started) {
    std::thread(watch_loop).detach();
    w.started = true;
  }
  w.cv.notify_all();
}
void ReadWatch::end() {
  if (--watch_depth > 0) return;
  --g_reading;
  Watches& w = watches();
  std::lock_guard<std::mutex> lk(w.m);
  w.open.erase(std::this_thread::get_id());
  w.cv.notify_all();
}
ReadWatch::ReadWatch(const std::string& path) { ReadWatch::begin(path); }
ReadWatch::~ReadWatch() { ReadWatch::end(); }

namespace {
hid_t open_readonly(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError("'" + path + "' is not a regular file (a FIFO, device or directory): refused before opening it");
  return H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
}

void check(herr_t e, const std::string& what) {
  if (e < 0) throw IoError("HDF5 error: " + what + " (full file system or I/O error?)");
}

hid_t open_obj(hid_t file, const std::string& path) {
  hid_t o = H5Oopen(file, path.c_str(), H5P_DEFAULT);
  if (o < 0) throw std::runtime_error("HDF5: no object " + path);
  return o;
}

template <class T>
void write_ds(hid_t file, const std::string& path, const std::vector<T>& v, hid_t type) {
  hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
  hsize_t maxdims[1] = {H5S_UNLIMITED};
  hid_t space = H5Screate_simple(1, dims, maxdims);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  hsize_t chunk[1] = {std::max<hsize_t>(1, std::min<hsize_t>(v.size(), 4096))};
  H5Pset_chunk(dcpl, 1, chunk);
  if (v.size() > 4096) H5Pset_deflate(dcpl, 4);
  hid_t ds = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (ds < 0) throw IoError("HDF5: cannot create dataset " + path + " (full file system or I/O error?)");
  if (!v.empty()) check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write " + path);
  H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(space);
}

template <class T>
std::vector<T> read_ds(hid_t file, const std::string& path, hid_t type) {
  hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) throw InputError("sample file: missing dataset " + path);
  // what the file holds is an input: a string, compound or corrupt dataset is InputError (exit 2) naming
  // it, not an I/O error (issue 30)
  hid_t space = H5Dget_space(ds), ft = H5Dget_type(ds);
  const hssize_t n = space < 0 ? -1 : H5Sget_simple_extent_npoints(space);
  const H5T_class_t cls = ft < 0 ? H5T_NO_CLASS : H5Tget_class(ft);
  const int rank = space < 0 ? -1 : H5Sget_simple_extent_ndims(space);
  if (ft >= 0) H5Tclose(ft);
  std::string bad;
  if (n < 0 || rank < 0) bad = "unreadable shape (a corrupt file?)";
  else if (cls != H5T_INTEGER && cls != H5T_FLOAT) bad = "not numbers (HDF5 type class " + std::to_string(static_cast<int>(cls)) + ")";
  else if (rank > 1) bad = "has " + std::to_string(rank) + " dimensions, expected a column";
  std::vector<T> v;
  if (bad.empty()) {
    v.resize(static_cast<std::size_t>(n));
    if (n > 0 && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) bad = "its data cannot be read (a corrupt file?)";
  }
  if (space >= 0) H5Sclose(space);
  H5Dclose(ds);
  if (!bad.empty()) throw InputError("dataset " + path + ": " + bad);
  return v;
}

bool exists(hid_t file, const std::string& path) {
  return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0;
}

std::string read_str_attr(hid_t file, const std::string& obj, const std::string& name) {
  hid_t o = open_obj(file, obj);
  if (H5Aexists(o, name.c_str()) <= 0) {
    H5Oclose(o);
    return "";
  }
  hid_t a = H5Aopen(o, name.c_str(), H5P_DEFAULT);
  hid_t t = H5Aget_type(a);
  std::string out;
  if (H5Tis_variable_str(t) > 0) {
    char* buf = nullptr;
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_size(mt, H5T_VARIABLE);
    H5Tset_cset(mt, H5Tget_cset(t));
    if (H5Aread(a, mt, &buf) >= 0 && buf) {
      out = buf;
      H5free_memory(buf);
    }
    H5Tclose(mt);
  } else {
    std::size_t sz = H5Tget_size(t);
    std::string s(sz, '\0');
    H5Aread(a, t, &s[0]);
    out = s.c_str();
  }
  H5Tclose(t);
  H5Aclose(a);
  H5Oclose(o);
  return out;
}

template <class T>
T read_num_attr(hid_t file, const std::string& obj, const std::string& name, hid_t type, T def) {
  hid_t o = open_obj(file, obj);
  T v = def;
  if (H5Aexists(o, name.c_str()) > 0) {
    hid_t a = H5Aopen(o, name.c_str(), H5P_DEFAULT);
    H5Aread(a, type, &v);
    H5Aclose(a);
  }
  H5Oclose(o);
  return v;
}

// The genesis quality record's fields (GenesisQuality::for_each_field) as attributes of /genesis: bools as
// 0/1 integers, an absent attribute (a sample saved before the field existed) keeps the default.
void read_quality_attr(hid_t f, const char* name, std::int64_t& v) { v = read_num_attr<std::int64_t>(f, "/genesis", name, H5T_NATIVE_INT64, v); }
void read_quality_attr(hid_t f, const char* name, double& v) { v = read_num_attr<double>(f, "/genesis", name, H5T_NATIVE_DOUBLE, v); }
void read_quality_attr(hid_t f, const char* name, bool& v) { v = read_num_attr<std::int64_t>(f, "/genesis", name, H5T_NATIVE_INT64, v) != 0; }
void read_quality_attr(hid_t f, const char* name, std::string& v) { v = read_str_attr(f, "/genesis", name); }
void write_quality_attr(H5Writer& w, const char* name, std::int64_t v) { w.attr("/genesis", name, v); }
void write_quality_attr(H5Writer& w, const char* name, double v) { w.attr("/genesis", name, v); }
void write_quality_attr(H5Writer& w, const char* name, bool v) { w.attr("/genesis", name, static_cast<std::int64_t>(v)); }
void write_quality_attr(H5Writer& w, const char* name, const std::string& v) { w.attr("/genesis", name, v); }

}  // namespace

// The file is built in memory (HDF5's core driver, no backing store) and written to disk by close() with
// plain checked writes: a full disk or an I/O error is then an error message, never a crash inside the
// HDF5 library or a file half written.
namespace {
/// A new temporary file at `part`, never through a link: whatever is there (a stale .part, or a symlink
/// someone planted, issue 30) is removed first (unlink removes the link, not its target), then the file is
/// created exclusively (O_EXCL | O_NOFOLLOW). nullptr with errno set on failure.
std::FILE* create_part(const std::string& part) {
  ::unlink(part.c_str());
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return nullptr;
  std::FILE* f = ::fdopen(fd, "wb");
  if (!f) ::close(fd);
  return f;
}
}  // namespace

void refuse_replacing_other_kind(const std::string& path, const std::string& kind) {
  const ReadWatch watch(path);
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0) return;  // nothing there
  if (!S_ISREG(st.st_mode)) throw InputError("'" + path + "' exists and is not a regular file: not replaced");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError("'" + path + "' exists and is not an HDF5 file of pcc_lab: not replaced (delete it or choose another name)");
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError("'" + path + "' exists and cannot be read: not replaced");
  std::string old;
  try {
    old = read_str_attr(f, "/", "kind");
  } catch (...) {
  }
  H5Fclose(f);
  if (old != kind)
    throw InputError("'" + path + "' is a " + (old.empty() ? std::string("file without a kind") : old) + " file: not replaced by a " +
                     kind + " (delete it or choose another name)");
}

H5Writer::H5Writer(const std::string& path) : path_(path), part_(path + ".part") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  {  // the folder must take the file: checked now, before any work goes into it
    std::FILE* probe = create_part(part_);
    if (!probe) throw InputError("cannot create HDF5 file '" + path + "' (is its folder there and writable?)");
    std::fclose(probe);
    std::remove(part_.c_str());
  }
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 20, 0);  // grow in 1 MiB steps, never touch the disk
  file_ = H5Fcreate(part_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file_ < 0) throw InputError("cannot create HDF5 file '" + path + "'");
}
H5Writer::~H5Writer() {
  if (file_ >= 0) H5Fclose(file_);  // abandoned (an exception on the way): nothing was written
}
void H5Writer::close() {
  if (file_ < 0) return;
  write_content_digest(*this);  // last: a file edited afterwards is refused (issue 30, digest.hpp)
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush " + path_);
  const ssize_t n = H5Fget_file_image(file_, nullptr, 0);
  std::vector<char> image(n > 0 ? static_cast<std::size_t>(n) : 0);
  const ssize_t got = n > 0 ? H5Fget_file_image(file_, image.data(), image.size()) : -1;
  H5Fclose(file_);
  file_ = -1;
  if (n <= 0 || got != n) throw IoError("cannot write '" + path_ + "': HDF5 could not produce the file image");
  std::FILE* f = create_part(part_);
  if (!f) throw IoError("cannot write '" + path_ + "': cannot create " + part_ + ": " + std::strerror(errno));
  const std::size_t w = std::fwrite(image.data(), 1, image.size(), f);
  const int e1 = w == image.size() ? 0 : errno;
  const int fl = std::fflush(f);
  const int e2 = fl == 0 ? 0 : errno;
  const int sy = fl == 0 ? ::fsync(::fileno(f)) : -1;
  const int e3 = sy == 0 ? 0 : errno;
  const int cl = std::fclose(f);
  if (w != image.size() || fl != 0 || sy != 0 || cl != 0) {
    std::remove(part_.c_str());
    const int e = e1 ? e1 : e2 ? e2 : e3 ? e3 : errno;
    throw IoError("cannot write '" + path_ + "': " + std::strerror(e) + " (" + std::to_string(image.size()) +
                  " bytes; nothing was replaced)");
  }
  if (std::rename(part_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(part_.c_str());
    throw IoError("cannot write '" + path_ + "': renaming " + part_ + " failed: " + std::strerror(e));
  }
}
void H5Writer::group(const std::string& path) {
  if (exists(file_, path)) return;
  hid_t g = H5Gcreate2(file_, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw std::runtime_error("HDF5: cannot create group " + path);
  H5Gclose(g);
}
void H5Writer::dataset(const std::string& p, const std::vector<double>& v, const std::string& u, const std::string& d) {
  write_ds(file_, p, v, H5T_NATIVE_DOUBLE);
  attr(p, "units", u);
  attr(p, "description", d);
}
void H5Writer::dataset(const std::string& p, const std::vector<std::int64_t>& v, const std::string& u, const std::string& d) {
  write_ds(file_, p, v, H5T_NATIVE_INT64);
  attr(p, "units", u);
  attr(p, "description", d);
}
void H5Writer::dataset(const std::string& p, const std::vector<std::int32_t>& v, const std::string& u, const std::string& d) {
  write_ds(file_, p, v, H5T_NATIVE_INT32);
  attr(p, "units", u);
  attr(p, "description", d);
}
void H5Writer::attr(const std::string& obj, const std::string& name, const std::string& value) {
  hid_t o = open_obj(file_, obj);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  hid_t s = H5Screate(H5S_SCALAR);
  if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
  hid_t a = H5Acreate2(o, name.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT);
  const char* c = value.c_str();
  check(H5Awrite(a, t, &c), "attribute " + name);
  H5Aclose(a);
  H5Sclose(s);
  H5Tclose(t);
  H5Oclose(o);
}
void H5Writer::attr(const std::string& obj, const std::string& name, double value) {
  hid_t o = open_obj(file_, obj);
  hid_t s = H5Screate(H5S_SCALAR);
  if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
  hid_t a = H5Acreate2(o, name.c_str(), H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), "attribute " + name);
  H5Aclose(a);
  H5Sclose(s);
  H5Oclose(o);
}
void H5Writer::attr(const std::string& obj, const std::string& name, std::int64_t value) {
  hid_t o = open_obj(file_, obj);
  hid_t s = H5Screate(H5S_SCALAR);
  if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
  hid_t a = H5Acreate2(o, name.c_str(), H5T_NATIVE_INT64, s, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_INT64, &value), "attribute " + name);
  H5Aclose(a);
  H5Sclose(s);
  H5Oclose(o);
}
void H5Writer::flush() { H5Fflush(file_, H5F_SCOPE_GLOBAL); }

void write_header(H5Writer& w, const Config& cfg, const std::map<std::string, std::string>& extra) {
  w.attr("/", "program", std::string("pcc_lab"));
  w.attr("/", "version", std::string(version()));
  // provenance: which build, when, how and where this file was made
  w.attr("/", "git_commit", std::string(git_commit()));
  w.attr("/", "created_utc", utc_now());
  w.attr("/", "command_line", command_line());
  w.attr("/", "host", host_name());
  w.attr("/", "seed", static_cast<std::int64_t>(cfg.seed));
  w.attr("/", "config", cfg.to_yaml());
  w.attr("/", "units", std::string("SI (m, kg, s, N, Pa, rad); disk thickness t in m"));
  for (const auto& kv : extra) w.attr("/", kv.first, kv.second);
}

namespace {
/// How a value of type M is stored: enums and integers of up to 32 bits as int32, wider integers as int64, the
/// rest as double.
template <class M>
struct Stored {
  using type = std::conditional_t<std::is_enum_v<M> || (std::is_integral_v<M> && sizeof(M) <= 4), std::int32_t,
                                  std::conditional_t<std::is_integral_v<M>, std::int64_t, double>>;
  static hid_t h5() {
    if constexpr (std::is_same_v<type, std::int32_t>) return H5T_NATIVE_INT32;
    else if constexpr (std::is_same_v<type, std::int64_t>) return H5T_NATIVE_INT64;
    else return H5T_NATIVE_DOUBLE;
  }
};

/// The stored arrays of a structure of arrays R (R::stored(), record.hpp) as datasets <group>/<name>.
template <class R>
void write_columns(H5Writer& w, const std::string& group, const R& soa) {
  for_each_column<R>([&](const auto& c) {
    using V = typename std::decay_t<decltype(c)>::type;
    using S = typename Stored<typename V::value_type>::type;
    const V& v = soa.*(c.member);
    if constexpr (std::is_same_v<typename V::value_type, S>) w.dataset(group + "/" + c.name, v, c.units, c.description);
    else w.dataset(group + "/" + c.name, std::vector<S>(v.begin(), v.end()), c.units, c.description);
  });
}

/// The stored arrays of R from <group>/<name>; every one of the first's length, or an error naming it.
template <class R>
void read_columns(hid_t f, const std::string& group, R& soa) {
  std::size_t n = 0;
  bool first = true;
  for_each_column<R>([&](const auto& c) {
    using V = typename std::decay_t<decltype(c)>::type;
    using E = typename V::value_type;
    const auto col = read_ds<typename Stored<E>::type>(f, group + "/" + c.name, Stored<E>::h5());
    if (first) n = col.size();
    first = false;
    if (col.size() != n)
      throw InputError(group + "/" + c.name + ": " + std::to_string(col.size()) + " rows, " + group + " has " + std::to_string(n));
    soa.*(c.member) = V(col.begin(), col.end());
  });
}
}  // namespace

void write_state(H5Writer& w, const Simulation& sim) {
  const auto& P = sim.particles;
  w.attr("/", "backend", sim.backend());  // engine backend that ran (results do not depend on it)
  w.group("/particles");
  w.attr("/particles", "count", static_cast<std::int64_t>(P.size()));
  write_columns(w, "/particles", P);
  const auto& B = sim.bonds;
  w.group("/bonds");
  w.attr("/bonds", "count", static_cast<std::int64_t>(B.size()));
  w.attr("/bonds", "intact", static_cast<std::int64_t>(B.count_intact()));
  write_columns(w, "/bonds", B);
  w.group("/walls");
  std::vector<double> pos, vel, force, stiffness;
  std::vector<std::int32_t> active;
  for (const auto& wl : sim.walls) {
    pos.push_back(wl.pos); vel.push_back(wl.vel); force.push_back(wl.force); active.push_back(wl.active);
    stiffness.push_back(wl.stiffness);
  }
  w.attr("/walls", "order", std::string("bottom, top, left, right"));
  w.dataset("/walls/position", pos, "m", "wall line position (y for bottom/top, x for left/right)");
  w.dataset("/walls/velocity", vel, "m/s", "wall velocity along its axis");
  w.dataset("/walls/force", force, "N", "normal force on the wall (compression +)");
  w.dataset("/walls/active", active, "-", "1 if the wall interacts");
  // the servo's gain of the next cycle depends on it (servo.hpp): a loaded sample continues as the saved one
  w.dataset("/walls/stiffness", stiffness, "N/m", "summed normal stiffness of the wall's contacts in the last cycle");
  w.group("/contacts");
  w.dataset("/contacts/i", sim.pairs.i, "-", "neighbour pair first index");
  w.dataset("/contacts/j", sim.pairs.j, "-", "neighbour pair second index");
  w.dataset("/contacts/fs", sim.pairs.fs, "N", "contact shear force history");
  w.dataset("/contacts/fn", sim.pairs.fn, "N", "contact normal force");
  if (sim.genesis.known) {  // the sample's genesis quality record (JSON key `genesis`), one attribute a field
    w.group("/genesis");
    GenesisQuality::for_each_field(sim.genesis, [&](const char* name, const auto& v, const char*, const char*) {
      write_quality_attr(w, name, v);
    });
  }
  w.attr("/", "step", static_cast<std::int64_t>(sim.step_count));
  w.attr("/", "time", sim.time);
  w.attr("/", "timestep", sim.dt);
}

// The columns, units and descriptions of /stress_strain and /cracks are those of the data schema
// (config/schema.yaml), which the data logger writes by too; a schema column this writer does not know
// is an error (schema and code must agree).
namespace {
template <class T>
void schema_dataset(H5Writer& w, const std::string& table, const std::string& name, const std::vector<T>& v) {
  const SchemaColumn& c = data_schema().column(table, name);
  w.dataset("/" + table + "/" + name, v, c.units, c.description);
}
void check_schema_covered(const std::string& table, const std::vector<std::string>& written) {
  for (const auto& c : data_schema().table(table))
    if (c.source != "logger" && std::find(written.begin(), written.end(), c.name) == written.end())
      throw std::logic_error("data schema: column " + table + "/" + c.name + " is not written by the C++ writer");
}

/// The table /<table> of records R, one dataset per field of R::fields() (record.hpp), with the schema's
/// units and descriptions; every schema column the C++ side writes must be a field (and back).
template <class R>
void write_table(H5Writer& w, const std::string& table, const std::vector<R>& rows) {
  w.group("/" + table);
  std::vector<std::string> written;
  for_each_field<R>([&](const auto& fd) {
    using S = typename Stored<typename std::decay_t<decltype(fd)>::type>::type;
    std::vector<S> col;
    col.reserve(rows.size());
    for (const auto& r : rows) col.push_back(static_cast<S>(r.*(fd.member)));
    schema_dataset(w, table, fd.name, col);
    written.push_back(fd.name);
  });
  check_schema_covered(table, written);
}

/// The records of table /<table> (every field's dataset, of equal lengths).
template <class R>
std::vector<R> read_table(hid_t f, const std::string& table) {
  std::vector<R> rows;
  bool first = true;
  for_each_field<R>([&](const auto& fd) {
    using M = typename std::decay_t<decltype(fd)>::type;
    using S = typename Stored<M>::type;
    const auto col = read_ds<S>(f, "/" + table + "/" + fd.name, Stored<M>::h5());
    if (first) rows.resize(col.size());
    if (col.size() != rows.size())
      throw InputError("/" + table + "/" + fd.name + ": " + std::to_string(col.size()) + " rows, the table has " +
                       std::to_string(rows.size()));
    first = false;
    // the values as a whole (issue 30: NaN rows gave a summary that looked valid): numbers finite, counts
    // and steps >= -1 (a bond index -1: none), enums 0-2 (CrackMode, CrackCause)
    for (std::size_t k = 0; k < col.size(); ++k) {
      bool ok = true;
      if constexpr (std::is_floating_point_v<S>) ok = std::isfinite(col[k]);
      else if constexpr (std::is_enum_v<M>) ok = col[k] >= 0 && col[k] <= 2;
      else ok = col[k] >= -1;
      if (!ok)
        throw InputError("/" + table + "/" + fd.name + ": row " + std::to_string(k) + " holds " +
                         std::to_string(static_cast<double>(col[k])) + (std::is_floating_point_v<S> ? " (values must be finite)" : " (out of range)"));
      rows[k].*(fd.member) = static_cast<M>(col[k]);
    }
  });
  return rows;
}
}  // namespace

void write_record(H5Writer& w, const std::vector<StressStrainSample>& rec) { write_table(w, "stress_strain", rec); }

void write_cracks(H5Writer& w, const std::vector<CrackEvent>& cracks) {
  write_table(w, "cracks", cracks);
  w.attr("/cracks", "mode_names", std::string("1: tensile, 2: shear"));
  w.attr("/cracks", "cause_names", std::string("0: load, 1: corrosion"));
}

void write_creep(H5Writer& w, const std::vector<CreepSample>& rec) { write_table(w, "creep", rec); }

void write_creep_result(const std::string& path, const Simulation& sim, const Config& cfg, const std::vector<CreepSample>& rec,
                        const std::string& summary_json) {
  refuse_replacing_other_kind(path, "creep_result");
  H5Writer w(path);
  write_header(w, cfg, {{"kind", "creep_result"}, {"summary_json", summary_json}});
  write_state(w, sim);
  write_cracks(w, sim.cracks);
  write_creep(w, rec);
  w.close();
}

void save_sample(const std::string& path, const Simulation& sim, const Config& cfg, const std::map<std::string, std::string>& extra,
                 const std::vector<CreepSample>* held) {
  refuse_replacing_other_kind(path, "sample");  // e.g. the data logger's file (issue 30)
  H5Writer w(path);
  auto e = extra;
  e["kind"] = "sample";
  write_header(w, cfg, e);
  write_state(w, sim);
  write_cracks(w, sim.cracks);
  if (held) write_creep(w, *held);
  w.close();
}

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

Config read_stored_config(const std::string& path) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = open_readonly(path);
  if (f < 0) throw InputError("cannot open sample file '" + path + "'");
  std::string text;
  try {
    text = read_str_attr(f, "/", "config");
  } catch (...) {
    text.clear();
  }
  H5Fclose(f);
  if (text.empty()) throw InputError("'" + path + "' has no config attribute (not a pcc_lab sample, result or checkpoint)");
  return Config::from_yaml_string(text, path + ":/config");
}

SampleTreatment read_sample_treatment(const std::string& path) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = open_readonly(path);
  if (f < 0) throw InputError("cannot open sample file '" + path + "'");
  SampleTreatment t;
  auto num = [&](const char* name, double def) {
    const std::string v = read_str_attr(f, "/", name);
    try {
      return v.empty() ? def : std::stod(v);
    } catch (...) {
      return def;
    }
  };
  const std::string sol = read_str_attr(f, "/", "solution");
  if (!sol.empty()) t.solution = sol;
  t.days = num("days", 0.0);
  t.bond_damage = num("bond_damage", 0.0);
  t.corrosion_cracks = static_cast<std::int64_t>(num("corrosion_cracks", 0.0));
  H5Fclose(f);
  return t;
}

std::vector<CreepSample> read_creep(const std::string& path) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = open_readonly(path);
  if (f < 0) throw InputError("cannot open creep result file '" + path + "'");
  try {
    if (!exists(f, "/creep")) throw InputError("no /creep (not a creep result file)");
    auto rows = read_table<CreepSample>(f, "creep");
    H5Fclose(f);
    return rows;
  } catch (...) {
    H5Fclose(f);
    throw;
  }
}

StoredTest read_stored_test(const std::string& path) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = open_readonly(path);
  if (f < 0) throw InputError("cannot open result file '" + path + "'");
  StoredTest t;
  try {
    for (const char* g : {"/stress_strain", "/cracks", "/particles"})
      if (!exists(f, g)) throw InputError("no " + std::string(g) + " (not a biaxial result file)");
    verify_content_digest(path, "result file", false);
    t.record = read_table<StressStrainSample>(f, "stress_strain");
    t.cracks = read_table<CrackEvent>(f, "cracks");
    // the first crack of the axial stage: stored since 2026-12; older files: the first crack at or after the
    // record's first step
    const std::int64_t flc = read_num_attr<std::int64_t>(f, "/cracks", "first_loading_crack", H5T_NATIVE_INT64, -1);
    if (flc >= 0) t.first_loading_crack = static_cast<std::size_t>(flc);
    else {
      const std::int64_t s0 = t.record.empty() ? 0 : t.record.front().step;
      while (t.first_loading_crack < t.cracks.size() && t.cracks[t.first_loading_crack].step < s0) ++t.first_loading_crack;
    }
    if (t.first_loading_crack > t.cracks.size()) throw InputError("/cracks first_loading_crack out of range");
    if (exists(f, "/flaws")) {
      const auto ap = read_ds<double>(f, "/flaws/aperture", H5T_NATIVE_DOUBLE);
      if (exists(f, "/flaws/cx")) {
        const auto fx = read_ds<double>(f, "/flaws/cx", H5T_NATIVE_DOUBLE), fy = read_ds<double>(f, "/flaws/cy", H5T_NATIVE_DOUBLE);
        const auto fl = read_ds<double>(f, "/flaws/length", H5T_NATIVE_DOUBLE), fa = read_ds<double>(f, "/flaws/angle", H5T_NATIVE_DOUBLE);
        for (std::size_t k = 0; k < fx.size(); ++k) {
          Flaw q;
          q.cx = fx[k]; q.cy = fy[k]; q.length = fl[k]; q.angle = fa[k]; q.aperture = ap[k];
          t.flaws.push_back(q);
        }
      } else {
        const auto x0 = read_ds<double>(f, "/flaws/x0", H5T_NATIVE_DOUBLE), y0 = read_ds<double>(f, "/flaws/y0", H5T_NATIVE_DOUBLE);
        const auto x1 = read_ds<double>(f, "/flaws/x1", H5T_NATIVE_DOUBLE), y1 = read_ds<double>(f, "/flaws/y1", H5T_NATIVE_DOUBLE);
        for (std::size_t k = 0; k < x0.size(); ++k) t.flaws.push_back(Flaw::from_segment(x0[k], y0[k], x1[k], y1[k], ap[k]));
      }
    }
    t.radii = read_ds<double>(f, "/particles/radius", H5T_NATIVE_DOUBLE);
    {  // one radius per particle, finite and > 0 (the crack analysis' length scale)
      hid_t ds = H5Dopen2(f, "/particles/id", H5P_DEFAULT);
      hssize_t n = -1;
      if (ds >= 0) {
        hid_t sp = H5Dget_space(ds);
        n = H5Sget_simple_extent_npoints(sp);
        H5Sclose(sp);
        H5Dclose(ds);
      }
      if (n >= 0 && static_cast<std::size_t>(n) != t.radii.size())
        throw InputError("/particles/radius: " + std::to_string(t.radii.size()) + " rows, /particles/id has " + std::to_string(n));
      if (t.radii.empty()) throw InputError("/particles/radius: no particles");
      for (std::size_t k = 0; k < t.radii.size(); ++k)
        if (!(std::isfinite(t.radii[k]) && t.radii[k] > 0))
          throw InputError("/particles/radius: row " + std::to_string(k) + " must be finite and > 0");
    }
    if (exists(f, "/summary")) t.summary_json = read_str_attr(f, "/summary", "summary_json");
  } catch (const std::exception& e) {
    H5Fclose(f);
    throw InputError("result file '" + path + "': " + e.what());
  }
  H5Fclose(f);
  return t;
}

std::string read_config_text(const std::string& path) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = open_readonly(path);
  if (f < 0) throw InputError("cannot open HDF5 file '" + path + "'");
  std::string s = read_str_attr(f, "/", "config");
  H5Fclose(f);
  return s;
}

namespace {
// Every field of a loaded state, checked before it reaches the engine: an error names the file, the
// dataset and the first bad row (instead of a numerical blow-up later).
void validate_state(const std::string& path, const Simulation& sim) {
  const auto& P = sim.particles;
  const std::size_t n = P.x.size();
  auto bad = [&](const std::string& what, std::size_t k) {
    throw InputError("sample file '" + path + "': " + what + " (row " + std::to_string(k) + ")");
  };
  for (const auto* v : {&P.y, &P.r, &P.vx, &P.vy, &P.w, &P.theta, &P.m, &P.I})
    if (v->size() != n) throw InputError("sample file '" + path + "': /particles datasets differ in length");
  if (P.id.size() != n) throw InputError("sample file '" + path + "': /particles/id differs in length");
  if (n == 0) throw InputError("sample file '" + path + "': no particles");
  const double xl = sim.walls[kLeft].pos, xr = sim.walls[kRight].pos, yb = sim.walls[kBottom].pos, yt = sim.walls[kTop].pos;
  if (!(std::isfinite(xl) && std::isfinite(xr) && std::isfinite(yb) && std::isfinite(yt) && xr > xl && yt > yb))
    throw InputError("sample file '" + path + "': /walls/position is not a box (left < right, bottom < top, finite)");
  for (std::size_t k = 0; k < n; ++k) {
    if (!(std::isfinite(P.r[k]) && P.r[k] > 0)) bad("/particles/radius must be finite and > 0", k);
    if (!(std::isfinite(P.x[k]) && std::isfinite(P.y[k]))) bad("/particles/x, y must be finite", k);
    if (!(std::isfinite(P.vx[k]) && std::isfinite(P.vy[k]) && std::isfinite(P.w[k]) && std::isfinite(P.theta[k])))
      bad("/particles/vx, vy, omega, theta must be finite", k);
    if (!(std::isfinite(P.m[k]) && P.m[k] > 0 && std::isfinite(P.I[k]) && P.I[k] > 0))
      bad("/particles/mass and inertia must be finite and > 0", k);
    if (P.x[k] < xl - P.r[k] || P.x[k] > xr + P.r[k] || P.y[k] < yb - P.r[k] || P.y[k] > yt + P.r[k])
      bad("/particles/x, y: the particle lies outside the walls", k);
  }
  {  // stable ids: outputs and the spatial order name particles by them
    std::vector<std::int64_t> ids(P.id);
    std::sort(ids.begin(), ids.end());
    if (ids.front() < 0) throw InputError("sample file '" + path + "': /particles/id must be >= 0 (found " + std::to_string(ids.front()) + ")");
    auto d = std::adjacent_find(ids.begin(), ids.end());
    if (d != ids.end()) throw InputError("sample file '" + path + "': /particles/id must be unique (" + std::to_string(*d) + " repeats)");
  }
  const auto& B = sim.bonds;
  const std::size_t nb = B.i.size();
  for (const auto* v : {&B.rbar0, &B.damage, &B.rbar, &B.kn, &B.ks, &B.fn, &B.fs, &B.mom, &B.sigma_c, &B.tau_c})
    if (v->size() != nb) throw InputError("sample file '" + path + "': /bonds datasets differ in length");
  if (B.j.size() != nb || B.intact.size() != nb || B.mode.size() != nb)
    throw InputError("sample file '" + path + "': /bonds datasets differ in length");
  for (std::size_t k = 0; k < nb; ++k) {
    if (B.i[k] < 0 || B.j[k] < 0 || static_cast<std::size_t>(B.i[k]) >= n || static_cast<std::size_t>(B.j[k]) >= n)
      bad("/bonds/i, j: a bond refers to a missing particle", k);
    if (B.i[k] == B.j[k]) bad("/bonds/i, j: a bond joins a particle to itself", k);
    if (!(std::isfinite(B.damage[k]) && B.damage[k] >= 0 && B.damage[k] <= 1)) bad("/bonds/damage must be in [0, 1]", k);
    if (!(std::isfinite(B.rbar[k]) && B.rbar[k] >= 0 && std::isfinite(B.rbar0[k]) && B.rbar0[k] > 0))
      bad("/bonds/radius must be finite and >= 0, radius0 > 0", k);
    if (!(std::isfinite(B.kn[k]) && B.kn[k] >= 0 && std::isfinite(B.ks[k]) && B.ks[k] >= 0))
      bad("/bonds/kn, ks must be finite and >= 0", k);
    if (!(std::isfinite(B.fn[k]) && std::isfinite(B.fs[k]) && std::isfinite(B.mom[k]))) bad("/bonds/fn, fs, moment must be finite", k);
    if (B.intact[k] != 0 && B.intact[k] != 1) bad("/bonds/intact must be 0 or 1", k);
    if (B.mode[k] < 0 || B.mode[k] > 2) bad("/bonds/mode must be 0 (none), 1 (tensile) or 2 (shear)", k);
    if ((B.intact[k] == 0) != (B.mode[k] != 0))  // a bond breaks in a mode (Simulation::break_bond), an intact one has none
      bad("/bonds/intact and mode disagree (a broken bond has mode 1 or 2, an intact one 0)", k);
    if (!(B.sigma_c[k] > 0 && B.tau_c[k] > 0) || std::isnan(B.sigma_c[k]) || std::isnan(B.tau_c[k]))
      bad("/bonds/sigma_c, tau_c must be > 0", k);
  }
  {  // one bond per pair of particles (issue 30: a duplicate bond was accepted)
    std::vector<std::pair<std::int32_t, std::int32_t>> pr;
    pr.reserve(nb);
    for (std::size_t k = 0; k < nb; ++k) pr.emplace_back(std::min(B.i[k], B.j[k]), std::max(B.i[k], B.j[k]));
    std::sort(pr.begin(), pr.end());
    const auto d = std::adjacent_find(pr.begin(), pr.end());
    if (d != pr.end())
      throw InputError("sample file '" + path + "': /bonds/i, j: particles " + std::to_string(d->first) + " and " +
                       std::to_string(d->second) + " are bonded twice");
  }
  // the contact history, as a whole record (issue 30: /contacts/fs 10 rows against 4924 read past its end):
  // equal lengths, pairs of existing particles with i < j, sorted and unique (the neighbour list's order)
  const auto& C = sim.pairs;
  const std::size_t nc = C.i.size();
  if (C.j.size() != nc || C.fs.size() != nc || C.fn.size() != nc)
    throw InputError("sample file '" + path + "': /contacts datasets differ in length (i " + std::to_string(nc) + ", j " +
                     std::to_string(C.j.size()) + ", fs " + std::to_string(C.fs.size()) + ", fn " + std::to_string(C.fn.size()) + ")");
  for (std::size_t k = 0; k < nc; ++k) {
    if (C.i[k] < 0 || C.j[k] < 0 || static_cast<std::size_t>(C.i[k]) >= n || static_cast<std::size_t>(C.j[k]) >= n)
      bad("/contacts/i, j: a contact refers to a missing particle", k);
    if (!(C.i[k] < C.j[k])) bad("/contacts/i, j: i must be below j", k);
    if (k > 0 && !(C.i[k - 1] < C.i[k] || (C.i[k - 1] == C.i[k] && C.j[k - 1] < C.j[k])))
      bad("/contacts/i, j: the pairs must be sorted and unique", k);
    if (!(std::isfinite(C.fs[k]) && std::isfinite(C.fn[k]))) bad("/contacts/fs, fn must be finite", k);
  }
}
}  // namespace

Config load_sample(const std::string& path, Simulation& sim) { return load_state_file(path, sim, "sample"); }

Config load_state_file(const std::string& path, Simulation& sim, const std::string& want_kind) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = open_readonly(path);
  if (f < 0) throw InputError("cannot open sample file '" + path + "'");
  try {
    if (!exists(f, "/particles") || !exists(f, "/bonds"))
      throw InputError("sample file '" + path + "' has no /particles or /bonds (not a pcc_lab sample)");
    // a result or a checkpoint is not a sample (its bonds are broken by the test it records)
    const std::string kind = read_str_attr(f, "/", "kind");
    // the kind is required (issue 30: a result with its kind attribute deleted passed as a sample)
    if (kind.empty())
      throw InputError("'" + path + "' has no root 'kind' attribute: not a pcc_lab " + want_kind + " (pcc_lab writes it in every file)");
    if (kind != want_kind)
      throw InputError("'" + path + "' is a " + kind + " file, not a " + want_kind +
                       (want_kind == "sample" ? " (use the sample a test started from: pcc_lab genesis --out, corrode --out)" : ""));
    if (want_kind != "checkpoint") verify_content_digest(path, want_kind + " file", false);  // load_checkpoint did
    Config stored = Config::from_yaml_string(read_str_attr(f, "/", "config"), path + ":/config");
    auto& P = sim.particles;
    P = Particles{};
    read_columns(f, "/particles", P);
    const std::size_t n = P.x.size();
    P.fx.assign(n, 0); P.fy.assign(n, 0); P.mz.assign(n, 0);
    auto& B = sim.bonds;
    B = Bonds{};
    read_columns(f, "/bonds", B);
    B.area.resize(B.size());
    B.inertia.resize(B.size());
    for (std::size_t k = 0; k < B.size(); ++k) {
      if (B.i[k] < 0 || B.j[k] < 0 || static_cast<std::size_t>(B.i[k]) >= n || static_cast<std::size_t>(B.j[k]) >= n)
        throw InputError("sample file '" + path + "': bond " + std::to_string(k) + " refers to a missing particle");
      // the stored radius is (1 - D_p) radius0 (Eq. 8): a record that disagrees is refused, not recomputed
      if (k < B.rbar.size() && k < B.damage.size() && k < B.rbar0.size() && std::isfinite(B.damage[k]) &&
          std::isfinite(B.rbar0[k]) &&  // a bad damage or radius0 is named by validate_state
          !(std::fabs(B.rbar[k] - (1.0 - B.damage[k]) * B.rbar0[k]) <= 1e-9 * std::fabs(B.rbar0[k])))
        throw InputError("sample file '" + path + "': /bonds/radius disagrees with (1 - damage) x radius0 (Eq. 8) (row " +
                         std::to_string(k) + ")");
      B.update_geometry(k, stored.sample.thickness);
    }
    auto pos = read_ds<double>(f, "/walls/position", H5T_NATIVE_DOUBLE);
    auto vel = read_ds<double>(f, "/walls/velocity", H5T_NATIVE_DOUBLE);
    auto frc = read_ds<double>(f, "/walls/force", H5T_NATIVE_DOUBLE);
    auto act = read_ds<std::int32_t>(f, "/walls/active", H5T_NATIVE_INT32);
    // samples saved before 2026-12-22 lack the stiffness: 0, the servo's default until the first cycle
    const auto stiff = exists(f, "/walls/stiffness") ? read_ds<double>(f, "/walls/stiffness", H5T_NATIVE_DOUBLE)
                                                     : std::vector<double>(4, 0.0);
    if (pos.size() != 4 || vel.size() != 4 || frc.size() != 4 || act.size() != 4 || stiff.size() != 4)
      throw InputError("sample file '" + path + "': /walls datasets must have 4 rows (left, right, bottom, top)");
    for (int k = 0; k < 4; ++k)
      if (!(std::isfinite(vel[k]) && std::isfinite(frc[k]) && std::isfinite(stiff[k]) && stiff[k] >= 0) || (act[k] != 0 && act[k] != 1))
        throw InputError("sample file '" + path + "': /walls/velocity, force, stiffness must be finite (stiffness >= 0), active 0 or 1 (row " +
                         std::to_string(k) + ")");
    for (int k = 0; k < 4; ++k) {
      sim.walls[k].pos = pos[k]; sim.walls[k].vel = vel[k]; sim.walls[k].force = frc[k]; sim.walls[k].active = act[k];
      sim.walls[k].stiffness = k < static_cast<int>(stiff.size()) ? stiff[k] : 0.0;
      sim.walls[k].cand.clear(); sim.walls[k].cand_fs.clear();
    }
    sim.pairs = PairList{};
    {  // the contact history is one record: all of its columns or none (issue 30: a deleted /contacts/i passed)
      int have = 0;
      for (const char* c : {"/contacts/i", "/contacts/j", "/contacts/fs", "/contacts/fn"}) have += exists(f, c) ? 1 : 0;
      if (have != 0 && have != 4) throw InputError("sample file '" + path + "': /contacts lacks some of its datasets i, j, fs, fn");
    }
    if (exists(f, "/contacts/i")) {
      sim.pairs.i = read_ds<std::int32_t>(f, "/contacts/i", H5T_NATIVE_INT32);
      sim.pairs.j = read_ds<std::int32_t>(f, "/contacts/j", H5T_NATIVE_INT32);
      sim.pairs.fs = read_ds<double>(f, "/contacts/fs", H5T_NATIVE_DOUBLE);
      sim.pairs.fn = read_ds<double>(f, "/contacts/fn", H5T_NATIVE_DOUBLE);
    }
    sim.cracks.clear();
    if (exists(f, "/cracks/step")) sim.cracks = read_table<CrackEvent>(f, "cracks");
    sim.genesis = GenesisQuality{};
    if (exists(f, "/genesis")) {
      sim.genesis.known = true;
      GenesisQuality::for_each_field(sim.genesis, [&](const char* name, auto& v, const char*, const char*) {
        read_quality_attr(f, name, v);
      });
    }
    sim.step_count = read_num_attr<std::int64_t>(f, "/", "step", H5T_NATIVE_INT64, 0);
    sim.time = read_num_attr<double>(f, "/", "time", H5T_NATIVE_DOUBLE, 0.0);
    sim.dt = read_num_attr<double>(f, "/", "timestep", H5T_NATIVE_DOUBLE, 0.0);
    H5Fclose(f);
    f = -1;
    validate_state(path, sim);
    sim.invalidate();
    return stored;
  } catch (...) {
    if (f >= 0) H5Fclose(f);
    throw;
  }
}

namespace {
/// Integer, flag and enum members of the checkpoint, carried as int64 attributes.
struct CheckpointInts {
  std::int64_t need_rebuild = 0, context_cause = 0, phase = 0, held = 0, hold = 0, confined = 0;
};
/// The scalar attributes of /checkpoint, listed once for writing and reading: f(name, field) with a
/// double or int64 field.
template <class F>
void checkpoint_scalars(Simulation::EngineState& es, ContactParams& cp, double& ctx_strain, BiaxialTestState& ts,
                        CheckpointInts& n, F&& f) {
  f("skin", es.skin);
  f("builds", es.builds);
  f("spatial_sorts", es.spatial_sorts);  // absent in older checkpoints: 0
  f("wall_moved", es.wall_moved);
  f("max_disp2", es.max_disp2);
  f("max_v2", es.max_v2);
  f("need_rebuild", n.need_rebuild);
  f("thickness", cp.thickness);
  f("contact_modulus", cp.contact_modulus);
  f("stiffness_ratio", cp.stiffness_ratio);
  f("friction", cp.friction);
  f("wall_modulus", cp.wall_modulus);
  f("wall_friction", cp.wall_friction);
  f("damping", cp.damping);
  f("context_axial_strain", ctx_strain);
  f("context_cause", n.context_cause);
  f("test_phase", n.phase);
  f("test_start_step", ts.start_step);
  f("test_loading_start_step", ts.loading_start_step);
  f("test_spatial_sorts0", ts.spatial_sorts0);
  f("test_H0", ts.H0);
  f("test_W0", ts.W0);
  f("test_next_record", ts.next_record);
  f("test_peak_axial", ts.peak_axial);
  f("test_confinement_error_max", ts.confinement_error_max);
  f("test_confinement_error_step_max", ts.confinement_error_step_max);
  f("test_servo_integral_left", ts.servo_integral[0]);
  f("test_servo_integral_right", ts.servo_integral[1]);
  f("test_release_from", ts.release_from);
  f("test_held", n.held);
  f("test_hold", n.hold);
  f("test_confined", n.confined);
  f("test_first_crack", ts.first_crack);
  f("test_axial_strain_rate", ts.axial_strain_rate);
  f("test_stop_at_fraction_of_peak", ts.stop_at_fraction_of_peak);
  f("test_max_axial_strain", ts.max_axial_strain);
}
}  // namespace

void write_checkpoint(const std::string& path, const Simulation& sim, const Config& cfg, const BiaxialTest& test,
                      const std::string& job_json) {
  const std::string tmp = path + ".tmp";
  {
    H5Writer w(tmp);
    write_header(w, cfg, {{"kind", "checkpoint"}});
    write_state(w, sim);
    write_cracks(w, sim.cracks);
    write_record(w, test.record());
    w.group("/checkpoint");
    const std::string g = "/checkpoint";
    w.dataset(g + "/contact_kn", sim.pairs.kn, "N/m", "contact normal stiffness of each listed pair");
    w.dataset(g + "/contact_ks", sim.pairs.ks, "N/m", "contact shear stiffness of each listed pair");
    std::vector<std::int32_t> cand;
    std::vector<std::int64_t> ncand;
    std::vector<double> cfs, wsh, wst, wpos0;
    std::vector<std::int64_t> wct;
    const Simulation::EngineState es = sim.engine_state();
    for (int k = 0; k < 4; ++k) {
      const Wall& wl = sim.walls[k];
      cand.insert(cand.end(), wl.cand.begin(), wl.cand.end());
      cfs.insert(cfs.end(), wl.cand_fs.begin(), wl.cand_fs.end());
      ncand.push_back(static_cast<std::int64_t>(wl.cand.size()));
      wsh.push_back(wl.shear_force);
      wst.push_back(wl.stiffness);
      wct.push_back(wl.contacts);
      wpos0.push_back(es.wall_pos0[k]);
    }
    w.dataset(g + "/wall_candidates", cand, "-", "wall contact candidates, walls in /walls order");
    w.dataset(g + "/wall_candidate_count", ncand, "-", "candidates per wall");
    w.dataset(g + "/wall_candidate_fs", cfs, "N", "shear history of each wall candidate");
    w.dataset(g + "/wall_shear_force", wsh, "N", "tangential force on each wall");
    w.dataset(g + "/wall_stiffness", wst, "N/m", "summed contact stiffness of each wall");
    w.dataset(g + "/wall_contacts", wct, "-", "contacts of each wall");
    w.dataset(g + "/wall_position_at_rebuild", wpos0, "m", "wall positions at the last list rebuild");
    w.dataset(g + "/x0", es.x0, "m", "particle x at the last list rebuild");
    w.dataset(g + "/y0", es.y0, "m", "particle y at the last list rebuild");
    w.dataset(g + "/r0", es.r0, "m", "particle radius at the last list rebuild");
    BiaxialTestState ts = test.state();
    Simulation::EngineState est = es;
    ContactParams cpar = sim.params;
    double ctx_strain = sim.context_axial_strain;
    CheckpointInts n{est.need_rebuild, static_cast<std::int64_t>(sim.context_cause), ts.phase, ts.held, ts.hold, ts.confined};
    checkpoint_scalars(est, cpar, ctx_strain, ts, n, [&](const char* name, auto& v) { w.attr(g, name, v); });
    w.attr(g, "test_stop_reason", ts.stop_reason.empty() ? std::string("-") : ts.stop_reason);
    w.attr(g, "rng", std::string("none: the random numbers are all drawn in genesis, before any checkpoint"));
    w.attr(g, "job_json", job_json);
    w.close();
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw InputError("cannot write checkpoint '" + path + "' (rename from " + tmp + " failed)");
}

Checkpoint load_checkpoint(const std::string& path, Simulation& sim) {
  const ReadWatch watch(path);
  Checkpoint cp;
  std::string kind;
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    hid_t f = open_readonly(path);
    if (f < 0) throw InputError("cannot open checkpoint file '" + path + "'");
    try {
      kind = exists(f, "/checkpoint") ? read_str_attr(f, "/", "kind") : std::string();
    } catch (...) {
      kind.clear();
    }
    H5Fclose(f);
  }
  if (kind != "checkpoint")
    throw InputError("'" + path + "' is not a pcc_lab checkpoint (no /checkpoint: a test writes one every checkpoint_every cycles when asked)");
  verify_content_digest(path, "checkpoint", true);
  cp.config = load_state_file(path, sim, "checkpoint");
  const StoredTest st = read_stored_test(path);
  hid_t f = open_readonly(path);
  try {
    const std::string g = "/checkpoint";
    sim.pairs.kn = read_ds<double>(f, g + "/contact_kn", H5T_NATIVE_DOUBLE);
    sim.pairs.ks = read_ds<double>(f, g + "/contact_ks", H5T_NATIVE_DOUBLE);
    const auto cand = read_ds<std::int32_t>(f, g + "/wall_candidates", H5T_NATIVE_INT32);
    const auto ncand = read_ds<std::int64_t>(f, g + "/wall_candidate_count", H5T_NATIVE_INT64);
    const auto cfs = read_ds<double>(f, g + "/wall_candidate_fs", H5T_NATIVE_DOUBLE);
    const auto wsh = read_ds<double>(f, g + "/wall_shear_force", H5T_NATIVE_DOUBLE);
    const auto wst = read_ds<double>(f, g + "/wall_stiffness", H5T_NATIVE_DOUBLE);
    const auto wct = read_ds<std::int64_t>(f, g + "/wall_contacts", H5T_NATIVE_INT64);
    const auto wpos0 = read_ds<double>(f, g + "/wall_position_at_rebuild", H5T_NATIVE_DOUBLE);
    if (ncand.size() != 4 || wsh.size() != 4 || wst.size() != 4 || wct.size() != 4 || wpos0.size() != 4 ||
        cand.size() != cfs.size())
      throw InputError("checkpoint '" + path + "': malformed wall candidates");
    Simulation::EngineState es;
    std::size_t off = 0;
    for (int k = 0; k < 4; ++k) {
      Wall& wl = sim.walls[k];
      const std::size_t m = static_cast<std::size_t>(ncand[k]);
      if (off + m > cand.size()) throw InputError("checkpoint '" + path + "': malformed wall candidates");
      wl.cand.assign(cand.begin() + off, cand.begin() + off + m);
      wl.cand_fs.assign(cfs.begin() + off, cfs.begin() + off + m);
      for (auto c : wl.cand)
        if (c < 0 || static_cast<std::size_t>(c) >= sim.particles.size())
          throw InputError("checkpoint '" + path + "': a wall candidate names a missing particle");
      off += m;
      wl.shear_force = wsh[k];
      wl.stiffness = wst[k];
      wl.contacts = static_cast<int>(wct[k]);
      es.wall_pos0[k] = wpos0[k];
    }
    for (std::size_t k = 0; k < sim.pairs.size(); ++k)
      if (sim.pairs.i[k] < 0 || sim.pairs.j[k] <= sim.pairs.i[k] ||
          static_cast<std::size_t>(sim.pairs.j[k]) >= sim.particles.size())
        throw InputError("checkpoint '" + path + "': contact " + std::to_string(k) + " names a missing particle");
    es.x0 = read_ds<double>(f, g + "/x0", H5T_NATIVE_DOUBLE);
    es.y0 = read_ds<double>(f, g + "/y0", H5T_NATIVE_DOUBLE);
    es.r0 = read_ds<double>(f, g + "/r0", H5T_NATIVE_DOUBLE);
    BiaxialTestState& ts = cp.test;
    CheckpointInts n{};
    checkpoint_scalars(es, sim.params, sim.context_axial_strain, ts, n, [&](const char* name, auto& v) {
      using T = std::decay_t<decltype(v)>;
      v = read_num_attr<T>(f, g, name, std::is_same<T, double>::value ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64, T{});
    });
    es.need_rebuild = n.need_rebuild != 0;
    sim.context_cause = static_cast<CrackCause>(n.context_cause);
    ts.phase = static_cast<int>(n.phase);
    ts.held = static_cast<int>(n.held);
    ts.hold = n.hold != 0;
    ts.confined = n.confined != 0;
    ts.record = st.record;
    ts.stop_reason = read_str_attr(f, g, "test_stop_reason");
    if (ts.stop_reason == "-") ts.stop_reason.clear();
    cp.job_json = read_str_attr(f, g, "job_json");
    H5Fclose(f);
    sim.restore_engine_state(es);
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  return cp;
}

void write_result(const std::string& path, const Simulation& sim, const Config& cfg, const BiaxialTest& test,
                  const nlohmann::ordered_json& summary, const std::vector<Flaw>& flaws) {
  std::lock_guard<std::mutex> lock(hdf5_mutex());
  refuse_replacing_other_kind(path, "biaxial_result");
  H5Writer w(path);
  std::map<std::string, std::string> extra{{"kind", "biaxial_result"}};
  if (summary.contains("solution")) extra["solution"] = summary["solution"].get<std::string>();
  if (summary.contains("days")) {
    std::ostringstream os;
    os << summary["days"].get<double>();
    extra["days"] = os.str();
    extra["label"] = extra["solution"] + (extra["solution"] == "air" ? "" : ", " + os.str() + " d");
  }
  write_header(w, cfg, extra);
  write_record(w, test.record());
  write_cracks(w, sim.cracks);
  w.attr("/cracks", "first_loading_crack", static_cast<std::int64_t>(test.first_loading_crack()));
  write_state(w, sim);
  w.group("/summary");
  for (const auto& kv : summary.items()) {
    if (kv.value().is_number_integer()) w.attr("/summary", kv.key(), static_cast<std::int64_t>(kv.value().get<long long>()));
    else if (kv.value().is_number()) w.attr("/summary", kv.key(), kv.value().get<double>());
    else if (kv.value().is_null()) w.attr("/summary", kv.key(), std::nan(""));
    else if (kv.value().is_string()) w.attr("/summary", kv.key(), kv.value().get<std::string>());
    else if (kv.value().is_array()) w.attr("/summary", kv.key(), kv.value().dump());
  }
  w.attr("/summary", "summary_json", summary.dump());
  if (!flaws.empty()) {
    w.group("/flaws");
    std::vector<double> x0, y0, x1, y1, ap;
    for (const auto& f : flaws) {
      double a, b, c, d;
      f.endpoints(a, b, c, d);
      x0.push_back(a); y0.push_back(b); x1.push_back(c); y1.push_back(d); ap.push_back(f.aperture);
    }
    w.dataset("/flaws/x0", x0, "m", "flaw start x");
    w.dataset("/flaws/y0", y0, "m", "flaw start y");
    w.dataset("/flaws/x1", x1, "m", "flaw end x");
    w.dataset("/flaws/y1", y1, "m", "flaw end y");
    w.dataset("/flaws/aperture", ap, "m", "flaw opening");
    std::vector<double> cx, cy, len, ang;
    for (const auto& f : flaws) {
      cx.push_back(f.cx); cy.push_back(f.cy); len.push_back(f.length); ang.push_back(f.angle);
    }
    w.dataset("/flaws/cx", cx, "m", "flaw centre x");
    w.dataset("/flaws/cy", cy, "m", "flaw centre y");
    w.dataset("/flaws/length", len, "m", "flaw length");
    w.dataset("/flaws/angle", ang, "rad", "flaw direction from +x");
  }
  w.close();
}

}  // namespace pcc
