// SPDX-License-Identifier: MIT
// Writing .npy arrays and .npz archives as numpy.save / numpy.savez(_compressed) do, for tests and
// the fuzz seeds (tests/model/smpl_npz_test.cc, fuzz/make_seeds.cc). Little-endian host assumed.
#pragma once

#include <zip.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bodyfit/model/npy.h"

namespace bodyfit::testing {

// .npy version 1.0 with raw little-endian data bytes.
inline std::string NpyRaw(const std::string& descr, const std::vector<size_t>& shape,
                   const std::string& data, bool fortran = false) {
  std::string header = "{'descr': '" + descr +
                       "', 'fortran_order': " + (fortran ? "True" : "False") +
                       ", 'shape': " + NpyShapeText(shape) + ", }";
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

// .npy of `values` given in row-major order; written in Fortran order if asked.
template <typename T>
std::string Npy(const std::string& descr, const std::vector<size_t>& shape,
                const std::vector<T>& values, bool fortran = false) {
  std::vector<T> stored = values;
  if (fortran) {
    std::vector<size_t> c_stride(shape.size(), 1);
    for (size_t k = shape.size(); k-- > 1;) c_stride[k - 1] = c_stride[k] * shape[k];
    for (size_t f = 0; f < values.size(); ++f) {  // f = i0 + d0 (i1 + d1 (i2 ...))
      size_t rest = f, c = 0;
      for (size_t k = 0; k < shape.size(); ++k) {
        c += (rest % shape[k]) * c_stride[k];
        rest /= shape[k];
      }
      stored[f] = values[c];
    }
  }
  std::string data(stored.size() * sizeof(T), '\0');
  if (!stored.empty()) std::memcpy(&data[0], stored.data(), data.size());
  return NpyRaw(descr, shape, data, fortran);
}

using Members = std::vector<std::pair<std::string, std::string>>;  // member name -> bytes

// Writes each member as "<name>.npy", stored or deflate-compressed, as numpy.savez(_compressed).
inline void WriteNpz(const std::string& path, const Members& members, bool deflate) {
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (archive == nullptr) throw std::runtime_error("cannot create " + path);
  for (const auto& [name, bytes] : members) {
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    const zip_int64_t index =
        zip_file_add(archive, (name + ".npy").c_str(), source, ZIP_FL_OVERWRITE);
    if (index < 0) {
      zip_source_free(source);
      zip_discard(archive);
      throw std::runtime_error("cannot add " + name);
    }
    zip_set_file_compression(archive, static_cast<zip_uint64_t>(index),
                             deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  if (zip_close(archive) != 0) {
    const std::string message = zip_strerror(archive);
    zip_discard(archive);
    throw std::runtime_error("cannot write " + path + ": " + message);
  }
}

}  // namespace bodyfit::testing
