// pcc_sim_node: a record (CrackEvent, StressStrainSample) as its ROS message, by field name. The record's
// descriptor (R::fields(), base/record.hpp) is the one list of its fields; the message's own list is its .msg
// file. fill_from_record walks the message's fields in declared order (the generated serializer's allInOne,
// the same visitor the ROS wire format uses) with their names (the message definition text) and copies each
// descriptor field of the same name. A new record field is its descriptor line plus a line in the .msg; a
// descriptor field that the message lacks is reported by unpublished_fields (checked by test_lab_msgs).
#pragma once
#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <cstddef>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "pcc_lab/base/record.hpp"

namespace pcc_ros {

/// The names of a message's own fields in declared order, from its definition (constants skipped; the
/// definitions of nested types, after the first "====" line, are not its fields).
template <class Msg>
std::vector<std::string> msg_field_names() {
  std::vector<std::string> names;
  std::istringstream is(ros::message_traits::Definition<Msg>::value());
  for (std::string line; std::getline(is, line);) {
    if (line.rfind("====", 0) == 0) break;
    line = line.substr(0, line.find('#'));
    if (line.find('=') != std::string::npos) continue;  // a constant
    std::istringstream ls(line);
    std::string type, name;
    if (ls >> type >> name) names.push_back(name);
  }
  return names;
}

namespace detail {
/// A serializer stream (the interface allInOne calls: next(member)) that assigns the record's field of the
/// same name to each message member it visits.
template <class R>
struct FillFromRecord {
  const R& rec;
  const std::vector<std::string>& names;
  std::size_t k = 0;
  std::size_t copied = 0;
  template <class T>
  void next(T& member) {
    const std::string& name = names.at(k++);
    pcc::for_each_field<R>([&](const auto& fd) {
      using M = typename std::decay_t<decltype(fd)>::type;
      if constexpr (std::is_arithmetic_v<T> && (std::is_arithmetic_v<M> || std::is_enum_v<M>)) {
        if (name == fd.name) {
          member = static_cast<T>(rec.*fd.member);
          ++copied;
        }
      }
    });
  }
};
}  // namespace detail

/// Copy every field of `rec` that `msg` has (by name; header and sequence number are the caller's). Returns
/// the number of fields copied.
template <class R, class Msg>
std::size_t fill_from_record(const R& rec, Msg& msg) {
  static const std::vector<std::string> names = msg_field_names<Msg>();
  detail::FillFromRecord<R> s{rec, names};
  ros::serialization::Serializer<Msg>::template allInOne<detail::FillFromRecord<R>, Msg&>(s, msg);
  return s.copied;
}

/// The descriptor fields of R that message Msg does not carry (empty when every stored field is published).
template <class R, class Msg>
std::vector<std::string> unpublished_fields() {
  const std::vector<std::string> names = msg_field_names<Msg>();
  std::vector<std::string> missing;
  pcc::for_each_field<R>([&](const auto& fd) {
    bool found = false;
    for (const auto& n : names) found = found || n == fd.name;
    if (!found) missing.push_back(fd.name);
  });
  return missing;
}

}  // namespace pcc_ros
