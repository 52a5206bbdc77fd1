// The state's canonical bytes: StateHash (their documented 64-bit hash), StateWriter and StateReader (a saved state), all fed by the state's one field list.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ftasim::engine {

// The canonical bytes of each field, in the order the field list visits them: integers and
// enums as 8 bytes, little-endian, two's complement; bools as one byte 0 or 1; doubles as the 8
// bytes of their IEEE-754 bit pattern (so -0 and 0 differ, as they can in what follows from
// them); a vector or an optional as its element count (8 bytes) and then its elements; Eigen
// objects as their coefficients in storage order (their size is the model's, not written).
// A field list is a template `visit_state(V& v)` calling v(field) for each field and
// v.fixed(n) for a count that the model fixes (written like an integer; a reader checks it).
template <class Derived>
class CanonicalEncoder {
 public:
  static_assert(std::endian::native == std::endian::little, "the canonical bytes are little-endian");
  static constexpr bool kReads = false;

  template <class T>
    requires std::is_integral_v<T> || std::is_enum_v<T>
  void operator()(T x) {
    if constexpr (std::is_same_v<T, bool>) {
      self().byte(x ? 1 : 0);
    } else {
      self().word(static_cast<std::uint64_t>(static_cast<std::int64_t>(x)));
    }
  }
  void operator()(double x) { self().word(std::bit_cast<std::uint64_t>(x)); }
  template <class D>
  void operator()(const Eigen::DenseBase<D>& m) {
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
    for (const char c : s) self().byte(static_cast<std::uint8_t>(c));
  }
  // A plain struct of fields: its visit_fields(v, x) (found by argument-dependent lookup).
  template <class T>
    requires requires(Derived& d, T& t) { visit_fields(d, t); }
  void operator()(const T& x) {
    visit_fields(self(), const_cast<T&>(x));  // the encoders only read
  }
  void fixed(std::uint64_t n) { (*this)(n); }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

// FNV-1a, 64 bits (offset basis 14695981039346656037, prime 1099511628211), over the canonical
// bytes. FNV-1a rather than a faster hash: it is one line to write again in any language, and
// the state of a level-5 run (about 300 kB) hashes in well under a millisecond.
class StateHash : public CanonicalEncoder<StateHash> {
 public:
  using CanonicalEncoder<StateHash>::operator();
  std::uint64_t value() const { return h_; }
  void byte(std::uint8_t b) {
    h_ ^= b;
    h_ *= 1099511628211ull;
  }
  void word(std::uint64_t w) {
    for (int i = 0; i < 8; ++i) byte(static_cast<std::uint8_t>(w >> (8 * i)));
  }
  void bytes(std::string_view s) {
    for (const char c : s) byte(static_cast<std::uint8_t>(c));
  }

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

// The canonical bytes themselves, appended to a string (a saved state's body).
class StateWriter : public CanonicalEncoder<StateWriter> {
 public:
  using CanonicalEncoder<StateWriter>::operator();
  void byte(std::uint8_t b) { out_.push_back(static_cast<char>(b)); }
  void word(std::uint64_t w) {
    char b[8];
    std::memcpy(b, &w, 8);
    out_.append(b, 8);
  }
  const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Why a saved state cannot be used: one line, without the file's name (the caller adds it).
struct StateFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads canonical bytes back into the fields of a field list (the objects already built from
// the model, so that Eigen objects have their sizes). Throws StateFileError when the bytes end
// early or a fixed count differs.
class StateReader {
 public:
  static constexpr bool kReads = true;
  explicit StateReader(std::string_view bytes) : p_(bytes.data()), end_(bytes.data() + bytes.size()) {}

  template <class T>
    requires std::is_integral_v<T> || std::is_enum_v<T>
  void operator()(T& x) {
    if constexpr (std::is_same_v<T, bool>) {
      const std::uint8_t b = byte();
      if (b > 1) throw StateFileError("damaged: a flag is neither 0 nor 1");
      x = b == 1;
    } else {
      x = static_cast<T>(static_cast<std::int64_t>(word()));
    }
  }
  void operator()(double& x) { x = std::bit_cast<double>(word()); }
  template <class D>
  void operator()(Eigen::DenseBase<D>& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) m.derived().data()[i] = std::bit_cast<double>(word());
  }
  template <class D>
  void operator()(Eigen::DenseBase<D>&& m) {
    (*this)(m);
  }
  void operator()(Eigen::Quaterniond& q) { (*this)(q.coeffs()); }
  template <class T>
  void operator()(std::vector<T>& v) {
    const std::uint64_t n = word();
    // Each element takes at least one byte: a count beyond what is left is damage, not a size.
    if (n > static_cast<std::uint64_t>(end_ - p_)) throw StateFileError("damaged: a count is larger than the file");
    v.resize(static_cast<std::size_t>(n));
    for (T& x : v) (*this)(x);
  }
  template <class T>
  void operator()(std::optional<T>& o) {
    bool has = false;
    (*this)(has);
    if (!has) {
      o.reset();
      return;
    }
    if (!o) o.emplace();
    (*this)(*o);
  }
  template <class T>
    requires requires(StateReader& r, T& t) { visit_fields(r, t); }
  void operator()(T& x) {
    visit_fields(*this, x);
  }
  void fixed(std::uint64_t expected) {
    if (word() != expected) throw StateFileError("it does not fit this scenario: a count of its model differs");
  }
  std::uint64_t word() {
    if (end_ - p_ < 8) throw StateFileError("truncated");
    std::uint64_t w;
    std::memcpy(&w, p_, 8);
    p_ += 8;
    return w;
  }
  std::uint8_t byte() {
    if (p_ == end_) throw StateFileError("truncated");
    return static_cast<std::uint8_t>(*p_++);
  }
  bool at_end() const { return p_ == end_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  const char* p_;
  const char* end_;
};

}  // namespace ftasim::engine
