// The state of a run as bytes, for checkpoints (issue 18): one archive type that either writes
// or reads, so that a class lists its state once, in one function, for both directions
// (`void state(StateArchive& ar)`: ar.pod(x); ar.vec(v); ...). Values are stored as their bytes
// (this build's layout): a checkpoint is read only by the build that wrote it, which the
// checkpoint file's header enforces. Every section starts with a tag, so that a reader that is
// out of step fails at once with the section's name instead of reading garbage.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace crackle::model {

/// Types stored as their bytes: trivially copyable ones, and others that are safe to copy with
/// memcpy (fixed-size Eigen vectors, specialized below).
template <class T>
struct bytewise : std::is_trivially_copyable<T> {};
template <class S, int R, int C, int O, int MR, int MC>
struct bytewise<Eigen::Matrix<S, R, C, O, MR, MC>> : std::bool_constant<(R > 0 && C > 0 && std::is_trivially_copyable_v<S>)> {};

class StateArchiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateArchive {
 public:
  /// An archive that appends to its buffer.
  static StateArchive writer() { return StateArchive(true, {}); }
  /// An archive that reads `bytes` (which must outlive it).
  static StateArchive reader(std::string_view bytes) { return StateArchive(false, bytes); }

  [[nodiscard]] bool loading() const { return !writing_; }
  [[nodiscard]] const std::string& bytes() const { return out_; }
  [[nodiscard]] bool at_end() const { return pos_ == in_.size(); }

  template <class T>
  void pod(T& x) {
    static_assert(bytewise<T>::value);
    raw(&x, sizeof(T));
  }
  template <class T>
  void vec(std::vector<T>& v) {
    static_assert(bytewise<T>::value);
    std::uint64_t n = v.size();
    pod(n);
    if (loading()) {
      if (n > (in_.size() - pos_) / (sizeof(T) > 0 ? sizeof(T) : 1)) fail("a vector longer than the data left");
      v.resize(static_cast<std::size_t>(n));
    }
    if (n > 0) raw(v.data(), static_cast<std::size_t>(n) * sizeof(T));
  }
  template <class T>
  void vecs(std::vector<std::vector<T>>& v) {
    std::uint64_t n = v.size();
    pod(n);
    if (loading()) {
      if (n > in_.size() - pos_) fail("a list longer than the data left");
      v.resize(static_cast<std::size_t>(n));
    }
    for (auto& x : v) vec(x);
  }
  /// A vector of pairs as the vector of firsts, then of seconds (std::pair is not trivially copyable).
  template <class A, class B>
  void pairs(std::vector<std::pair<A, B>>& v) {
    std::vector<A> a(v.size());
    std::vector<B> b(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) std::tie(a[k], b[k]) = v[k];
    vec(a);
    vec(b);
    if (loading()) {
      if (a.size() != b.size()) fail("pairs of unequal length");
      v.resize(a.size());
      for (std::size_t k = 0; k < v.size(); ++k) v[k] = {a[k], b[k]};
    }
  }
  void str(std::string& s) {
    std::uint64_t n = s.size();
    pod(n);
    if (loading()) {
      if (n > in_.size() - pos_) fail("a string longer than the data left");
      s.resize(static_cast<std::size_t>(n));
    }
    if (n > 0) raw(s.data(), static_cast<std::size_t>(n));
  }
  /// Writes the section name; reading checks it.
  void tag(std::string_view name) {
    std::string s(name);
    str(s);
    if (loading() && s != name) fail("expected section '" + std::string(name) + "', found '" + s.substr(0, 40) + "'");
  }

 private:
  StateArchive(bool writing, std::string_view in) : writing_(writing), in_(in) {}
  void raw(void* p, std::size_t n) {
    if (writing_) {
      out_.append(static_cast<const char*>(p), n);
      return;
    }
    if (n > in_.size() - pos_) fail("truncated");
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw StateArchiveError("checkpoint state: " + what + " (at byte " + std::to_string(pos_) + ")");
  }

  bool writing_;
  std::string out_;
  std::string_view in_;
  std::size_t pos_ = 0;
};

}  // namespace crackle::model
