// pcc_lab core: record descriptors. A record (a crack event, a stress-strain row) lists its stored fields
// once, as (name, member pointer) pairs in file order; the HDF5 tables (write and read, result files and
// checkpoints), the schema check against config/schema.yaml and the tests walk that one list, so a new field
// is one line in the record's `fields()` plus its use (and its column in config/schema.yaml, which the Python
// side reads). The shape follows LAMMPS's per-atom field lists (atom_vec_sphere.cpp: fields_grow, ...).
#pragma once
#include <tuple>
#include <utility>

namespace pcc {

/// One stored field of record R: its column name and the member that holds it.
template <class R, class M>
struct Field {
  const char* name;
  M R::*member;
  using type = M;
};
template <class R, class M>
constexpr Field<R, M> field(const char* name, M R::*member) {
  return {name, member};
}

/// One stored per-item array of a structure of arrays R (Particles, Bonds): its dataset name, the member
/// (a std::vector), its units and description (the HDF5 attributes).
template <class R, class V>
struct Column {
  const char* name;
  V R::*member;
  const char* units;
  const char* description;
  using type = V;
};
template <class R, class V>
constexpr Column<R, V> column(const char* name, V R::*member, const char* units, const char* description) {
  return {name, member, units, description};
}
/// f(column) for every stored array of R (R::stored(), a tuple of Column), in order.
template <class R, class F>
void for_each_column(F&& f) {
  std::apply([&](const auto&... c) { (f(c), ...); }, R::stored());
}

/// f(field) for every field of the record type R (R::fields(), a tuple of Field), in order.
template <class R, class F>
void for_each_field(F&& f) {
  std::apply([&](const auto&... fd) { (f(fd), ...); }, R::fields());
}

}  // namespace pcc
