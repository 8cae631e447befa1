// Counts of exactly equal values (doubles, or 3-vectors of them) by open addressing in one
// array, for the passes that find repeated readings (stuck_axis.cc, the robust stage's distinct
// readings). Written here because neither standard alternative was cheap: std::unordered_map's
// node per distinct value cost a fifth of a 2,000-sample calibration in allocations, and sorting
// every sample to find equal neighbours cost n log n, where a quantised axis has a few thousand
// distinct values however many samples there are.
//
// Equality is the values' own ==: 0.0 and -0.0 are one value (the first added names it), and a
// NaN, equal to nothing, is a value of its own each time it is added.
#ifndef IRONFIT_SOLVER_EQUAL_VALUES_H_
#define IRONFIT_SOLVER_EQUAL_VALUES_H_

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace ironfit {

// The bits of a double, with -0.0 as 0.0 (they compare equal, so they must hash alike).
inline uint64_t EqualityBits(double value) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return value == 0.0 ? 0 : bits;  // A select, not a branch: zeros are common in counts.
}

inline uint64_t EqualityBits(const Eigen::Vector3d& value) {
  // Distinct odd multipliers per coordinate, so that permuted coordinates hash apart.
  return EqualityBits(value.x()) * 0xD6E8FEB86659FD93ull ^
         EqualityBits(value.y()) * 0xA0761D6478BD642Full ^
         EqualityBits(value.z()) * 0xE7037ED1A0B428DBull;
}

// The values are kept in the order they were first added, densely; the table of open addressing
// holds only their indices (4 bytes a slot), so that it is small to clear and ForEach walks the
// values alone, not the empty slots between them.
template <typename Value>
class EqualValueCounts {
 public:
  // Room for `expected` distinct values without growing, at most 2,048 to start with (a quantised
  // axis has a few hundred to a few thousand however many samples there are).
  explicit EqualValueCounts(std::size_t expected = 0) {
    std::size_t capacity = 16;
    while (capacity < 2 * std::min<std::size_t>(expected, 2048)) capacity *= 2;
    Resize(capacity);
    // The values' room too: growing it from empty was a fifth of the stuck-axis search's time.
    entries_.reserve(capacity / 2);
  }

  void Add(const Value& value) {
    std::size_t i = Slot(value);
    while (slots_[i] != 0 && !(entries_[slots_[i] - 1].value == value)) i = (i + 1) & mask_;
    if (slots_[i] != 0) {
      ++entries_[slots_[i] - 1].count;
      return;
    }
    entries_.push_back({value, 1});
    slots_[i] = static_cast<uint32_t>(entries_.size());
    // At most half full, so that a probe ends within a few slots.
    if (2 * entries_.size() > slots_.size()) Resize(2 * slots_.size());
  }

  std::size_t distinct() const { return entries_.size(); }

  // f(value, count) for each distinct value, in the order they were first added.
  template <typename F>
  void ForEach(F f) const {
    for (const Entry& entry : entries_) f(entry.value, entry.count);
  }

 private:
  struct Entry {
    Value value;
    std::size_t count;
  };

  // Fibonacci hashing: the top bits of the product with 2⁶⁴/φ, which depend on every bit
  // (whole numbers, whose low mantissa bits are all 0, spread too).
  std::size_t Slot(const Value& value) const {
    return static_cast<std::size_t>((EqualityBits(value) * 0x9E3779B97F4A7C15ull) >> shift_);
  }

  void Resize(std::size_t capacity) {
    slots_.assign(capacity, 0);
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c /= 2) --shift_;
    for (std::size_t k = 0; k < entries_.size(); ++k) {
      std::size_t i = Slot(entries_[k].value);
      while (slots_[i] != 0) i = (i + 1) & mask_;
      slots_[i] = static_cast<uint32_t>(k + 1);
    }
  }

  std::vector<Entry> entries_;
  std::vector<uint32_t> slots_;  // 1 + the index of a value in entries_; 0: empty.
  std::size_t mask_ = 0;
  int shift_ = 64;
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_EQUAL_VALUES_H_
