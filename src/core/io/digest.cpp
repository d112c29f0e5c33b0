// Content digests of HDF5 files (issue 30, scope 4; digest.hpp). SHA-256 from OpenSSL's EVP interface.
#include "pcc_lab/io/digest.hpp"

#include <hdf5.h>
#include <openssl/evp.h>

#include <cstdint>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "pcc_lab/base/config.hpp"
#include "pcc_lab/io/hdf5_io.hpp"

namespace pcc {
namespace {
const char* const kDigest = "content_digest";
const char* const kObjects = "content_digest_objects";

/// SHA-256 of a byte stream, fed in pieces.
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) throw std::runtime_error("OpenSSL: SHA-256 unavailable");
  }
  void add(const void* p, std::size_t n) { EVP_DigestUpdate(ctx_.get(), p, n); }
  void add(const std::string& s) {
    const std::uint64_t n = s.size();  // length first: "ab"+"c" and "a"+"bc" differ
    add(&n, sizeof n);
    add(s.data(), s.size());
  }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_.get(), md, &n);
    static const char* d = "0123456789abcdef";
    std::string h;
    for (unsigned i = 0; i < n; ++i) h += {d[md[i] >> 4], d[md[i] & 15]};
    return h;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};

/// Feed the values of an attribute or dataset (`read(memtype, buffer)`) of file type `ft` and `n` elements:
/// numbers in their native form, strings as their characters (variable-length or fixed).
template <class Read>
void add_values(Sha256& h, hid_t ft, hssize_t n, Read read) {
  const H5T_class_t cls = H5Tget_class(ft);
  h.add(std::to_string(static_cast<int>(cls)) + ":" + std::to_string(n));
  if (n <= 0) return;
  if (cls == H5T_STRING && H5Tis_variable_str(ft) > 0) {
    hid_t mt = H5Tcopy(ft);  // the file's character set: HDF5 converts no ASCII <-> UTF-8
    std::vector<char*> v(static_cast<std::size_t>(n), nullptr);
    const bool ok = read(mt, v.data()) >= 0;
    if (!ok) h.add(std::string("\xff unreadable"));
    for (char* s : v) h.add(std::string(ok && s ? s : ""));
    if (ok) {
      hid_t sp = H5Screate_simple(1, std::vector<hsize_t>{static_cast<hsize_t>(n)}.data(), nullptr);
      H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, v.data());
      H5Sclose(sp);
    }
    H5Tclose(mt);
    return;
  }
  hid_t mt = cls == H5T_STRING ? H5Tcopy(ft) : H5Tget_native_type(ft, H5T_DIR_ASCEND);
  std::vector<unsigned char> buf(static_cast<std::size_t>(n) * H5Tget_size(mt));
  if (read(mt, buf.data()) < 0) buf.assign(1, 0xff);  // unreadable: a digest no intact file has
  h.add(buf.data(), buf.size());
  H5Tclose(mt);
}

struct Visit {
  std::map<std::string, std::string>* out;
};

herr_t attr_cb(hid_t loc, const char* name, const H5A_info_t*, void* op) {
  auto* v = static_cast<std::pair<std::string, std::map<std::string, std::string>*>*>(op);
  const std::string n = name;
  if (v->first == "/" && (n == kDigest || n == kObjects)) return 0;
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) return 0;
  hid_t ft = H5Aget_type(a), sp = H5Aget_space(a);
  Sha256 h;
  add_values(h, ft, H5Sget_simple_extent_npoints(sp), [&](hid_t mt, void* buf) { return H5Aread(a, mt, buf); });
  (*v->second)[v->first + "@" + n] = h.hex();
  H5Sclose(sp);
  H5Tclose(ft);
  H5Aclose(a);
  return 0;
}

herr_t object_cb(hid_t root, const char* rel, const H5O_info_t* info, void* op) {
  auto* out = static_cast<Visit*>(op)->out;
  const std::string path = std::string(rel) == "." ? "/" : "/" + std::string(rel);
  hid_t o = H5Oopen(root, rel, H5P_DEFAULT);
  if (o < 0) return 0;
  if (info->type == H5O_TYPE_DATASET) {
    hid_t ft = H5Dget_type(o), sp = H5Dget_space(o);
    Sha256 h;
    const int rank = H5Sget_simple_extent_ndims(sp);
    std::vector<hsize_t> dims(rank > 0 ? rank : 0);
    if (rank > 0) H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
    for (hsize_t d : dims) h.add(std::to_string(d));
    add_values(h, ft, H5Sget_simple_extent_npoints(sp), [&](hid_t mt, void* buf) { return H5Dread(o, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); });
    (*out)[path] = h.hex();
    H5Sclose(sp);
    H5Tclose(ft);
  } else {
    (*out)[path] = "group";
  }
  std::pair<std::string, std::map<std::string, std::string>*> a{path, out};
  hsize_t idx = 0;
  H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_INC, &idx, attr_cb, &a);
  H5Oclose(o);
  return 0;
}

std::string list_text(const std::map<std::string, std::string>& d) {
  std::string s;
  for (const auto& [k, v] : d) s += k + " " + v + "\n";
  return s;
}

std::string overall(const std::map<std::string, std::string>& d) {
  Sha256 h;
  h.add(list_text(d));
  return h.hex();
}

std::map<std::string, std::string> parse_list(const std::string& s) {
  std::map<std::string, std::string> d;
  std::istringstream is(s);
  std::string line;
  while (std::getline(is, line)) {
    const auto sp = line.rfind(' ');
    if (sp != std::string::npos) d[line.substr(0, sp)] = line.substr(sp + 1);
  }
  return d;
}

std::string root_string_attr(hid_t f, const char* name) {
  if (H5Aexists(f, name) <= 0) return {};
  hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  hid_t ft = H5Aget_type(a);
  std::string value;
  if (H5Tget_class(ft) == H5T_STRING && H5Tis_variable_str(ft) > 0) {
    hid_t mt = H5Tcopy(ft);
    char* c = nullptr;
    if (H5Aread(a, mt, &c) >= 0 && c) {
      value = c;
      H5free_memory(c);
    }
    H5Tclose(mt);
  }
  H5Tclose(ft);
  H5Aclose(a);
  return value;
}
}  // namespace

std::map<std::string, std::string> hdf5_object_digests(long long file) {
  std::map<std::string, std::string> d;
  Visit v{&d};
  H5Ovisit2(static_cast<hid_t>(file), H5_INDEX_NAME, H5_ITER_INC, object_cb, &v, H5O_INFO_BASIC);
  return d;
}

void write_content_digest(H5Writer& w) {
  w.flush();
  const auto d = hdf5_object_digests(w.id());
  w.attr("/", kObjects, list_text(d));
  w.attr("/", kDigest, overall(d));
}

void verify_content_digest(const std::string& path, const std::string& what, bool required) {
  const ReadWatch watch(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError("cannot open " + what + " '" + path + "'");
  const std::string stored = root_string_attr(f, kObjects), stored_all = root_string_attr(f, kDigest);
  const auto now = hdf5_object_digests(f);
  H5Fclose(f);
  if (stored.empty() && stored_all.empty() && !required) return;  // made by another tool: validated record by record
  if (stored.empty() || stored_all.empty())
    throw InputError(what + " '" + path + "' has no content digest (written by another tool or by an older pcc_lab): refused");
  const auto was = parse_list(stored);
  std::vector<std::string> diff;
  for (const auto& [k, v] : now)
    if (!was.count(k)) diff.push_back(k + " (added)");
    else if (was.at(k) != v) diff.push_back(k + " (changed)");
  for (const auto& [k, v] : was)
    if (!now.count(k)) diff.push_back(k + " (removed)");
  if (diff.empty() && overall(was) != stored_all) diff.push_back("the digest list itself (changed)");
  if (diff.empty()) return;
  std::string names;
  for (std::size_t i = 0; i < diff.size() && i < 8; ++i) names += (i ? ", " : "") + diff[i];
  if (diff.size() > 8) names += " and " + std::to_string(diff.size() - 8) + " more";
  throw InputError(what + " '" + path + "' was changed after pcc_lab wrote it: " + names +
                   (diff.size() == 1 ? " differs" : " differ") + " from its content digest; refused" +
                   (required ? " (resume only an untouched " + what + ")"
                             : " (to accept your edits, delete the root attributes content_digest and content_digest_objects: the file is then checked record by record)"));
}
}  // namespace pcc
