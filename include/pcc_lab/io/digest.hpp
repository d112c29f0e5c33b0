// Content digests of pcc_lab HDF5 files (issue 30, scope 4): a SHA-256 (OpenSSL) of every dataset's data and
// of every attribute, kept per object in the file itself, so that a file edited after it was written (a
// checkpoint's step counters, its config attribute, a record's column) is refused with the objects that
// differ named, not resumed into a hybrid test.
#pragma once
#include <map>
#include <string>

namespace pcc {
class H5Writer;

/// SHA-256 per object of an open HDF5 file: "PATH" for a dataset's data (type class, shape, bytes) and
/// "PATH@NAME" for each attribute; the digest attributes themselves are left out.
std::map<std::string, std::string> hdf5_object_digests(long long file);

/// Store the digests of everything written so far as root attributes `content_digest` (one SHA-256 over
/// the list) and `content_digest_objects` ("NAME SHA256" lines). H5Writer::close() calls it: every file
/// pcc_lab writes carries one.
void write_content_digest(H5Writer& w);

/// Recompute the digests of `path` and compare them with the stored ones: InputError (exit 2) when any
/// object differs, naming them, and when there is none and `required` (checkpoints). A sample or result
/// without a digest (made by the user's own tools) is not refused here: its readers validate every record.
void verify_content_digest(const std::string& path, const std::string& what, bool required);
}  // namespace pcc
