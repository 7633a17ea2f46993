// SPDX-License-Identifier: MIT
// Plain values to and from byte strings in host byte order, for the project's own binary formats
// (.bfm, .bps), which are little-endian: writers and readers check HostIsLittleEndian() or
// assume it (x86-64, aarch64).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace bodyfit {

// Appends the bytes of `value`.
template <typename T>
void AppendPod(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

// The value at `offset`; the caller has checked that sizeof(T) bytes are there.
template <typename T>
T ReadPod(const std::string& bytes, size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

inline bool HostIsLittleEndian() {
  const uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace bodyfit
