// HeldSignal: a physics-rate signal kept as its changes. What the controller computes once a
// control cycle (phase, set-points, virtual forces) and the drive commands hold between
// changes; the run record keeps each value once, with the step it starts at, instead of once
// per physics step. Reads by step index give the value the step saw (units: the signal's).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <vector>

namespace baleka {

template <class T>
class HeldSignal {
 public:
  HeldSignal() = default;
  // One value per step, as a plain column gives them.
  HeldSignal(const std::vector<T>& per_step) {  // NOLINT: a column converts implicitly
    reserve(per_step.size() / 8 + 1);
    for (const T& v : per_step) push_back(v);
  }

  // One more step with value v; a new change only where v differs (bit for bit) from the last.
  void push_back(const T& v) {
    if (value_.empty() || std::memcmp(&value_.back(), &v, sizeof(T)) != 0) {
      start_.push_back(n_);
      value_.push_back(v);
    }
    ++n_;
  }
  void reserve(std::size_t changes) {
    start_.reserve(changes);
    value_.reserve(changes);
  }

  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  // The value at step i (< size()): a binary search over the changes.
  T operator[](std::size_t i) const {
    const auto k = std::upper_bound(start_.begin(), start_.end(), i) - start_.begin();
    return value_[static_cast<std::size_t>(k > 0 ? k - 1 : 0)];
  }
  T back() const { return value_.back(); }
  T front() const { return value_.front(); }

  // The changes: value k holds from step change_step(k) to the next change (or the end).
  std::size_t changes() const { return value_.size(); }
  std::size_t change_step(std::size_t k) const { return start_[k]; }
  const T& change_value(std::size_t k) const { return value_[k]; }

  // One value per step (for plots and tests).
  std::vector<T> per_step() const {
    std::vector<T> out;
    out.reserve(n_);
    for (std::size_t k = 0; k < value_.size(); ++k) {
      const std::size_t end = k + 1 < start_.size() ? start_[k + 1] : n_;
      out.insert(out.end(), end - start_[k], value_[k]);
    }
    return out;
  }

 private:
  std::vector<std::size_t> start_;
  std::vector<T> value_;
  std::size_t n_ = 0;
};

}  // namespace baleka
