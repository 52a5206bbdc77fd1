// StateHash: the documented 64-bit hash of a simulation's state, fed field by field from the state's one field list.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ftasim::engine {

// FNV-1a, 64 bits (offset basis 14695981039346656037, prime 1099511628211), over the canonical
// bytes of each field in the order the field list visits them: integers and enums as 8 bytes,
// little-endian, two's complement; bools as one byte 0 or 1; doubles as the 8 bytes of their
// IEEE-754 bit pattern (so -0 and 0 differ, as they can in what follows from them); a vector or
// an optional as its element count (8 bytes) and then its elements; Eigen objects as their
// coefficients in storage order. FNV-1a rather than a faster hash: it is one line to write again
// in any language, and the state of a level-5 run (about 300 kB) hashes in well under a millisecond.
class StateHash {
 public:
  static_assert(std::endian::native == std::endian::little, "the canonical bytes are little-endian");

  template <class T>
    requires std::is_integral_v<T> || std::is_enum_v<T>
  void operator()(T x) {
    if constexpr (std::is_same_v<T, bool>) {
      byte(x ? 1 : 0);
    } else {
      word(static_cast<std::uint64_t>(static_cast<std::int64_t>(x)));
    }
  }
  void operator()(double x) { word(std::bit_cast<std::uint64_t>(x)); }
  template <class Derived>
  void operator()(const Eigen::DenseBase<Derived>& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) (*this)(static_cast<double>(m.derived().data()[i]));
  }
  void operator()(const Eigen::Quaterniond& q) { (*this)(q.coeffs()); }
  template <class T>
  void operator()(const std::vector<T>& v) {
    (*this)(v.size());
    for (const T& x : v) (*this)(x);
  }
  template <class T>
  void operator()(const std::optional<T>& o) {
    (*this)(o.has_value());
    if (o) (*this)(*o);
  }
  void operator()(std::string_view s) {
    (*this)(s.size());
    for (const char c : s) byte(static_cast<std::uint8_t>(c));
  }

  std::uint64_t value() const { return h_; }

 private:
  void byte(std::uint8_t b) {
    h_ ^= b;
    h_ *= 1099511628211ull;
  }
  void word(std::uint64_t w) {
    for (int i = 0; i < 8; ++i) byte(static_cast<std::uint8_t>(w >> (8 * i)));
  }
  std::uint64_t h_ = 14695981039346656037ull;
};

}  // namespace ftasim::engine
