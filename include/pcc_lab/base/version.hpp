#pragma once
namespace pcc {
inline const char* version() { return "0.1.0"; }
}  // namespace pcc
