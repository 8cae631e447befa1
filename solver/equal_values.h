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
  if (value != 0.0) std::memcpy(&bits, &value, sizeof(bits));
  return bits;
}

inline uint64_t EqualityBits(const Eigen::Vector3d& value) {
  // Distinct odd multipliers per coordinate, so that permuted coordinates hash apart.
  return EqualityBits(value.x()) * 0xD6E8FEB86659FD93ull ^
         EqualityBits(value.y()) * 0xA0761D6478BD642Full ^
         EqualityBits(value.z()) * 0xE7037ED1A0B428DBull;
}

template <typename Value>
class EqualValueCounts {
 public:
  // Room for `expected` distinct values without growing, at most 4,096 to start with.
  explicit EqualValueCounts(std::size_t expected = 0) {
    std::size_t capacity = 16;
    while (capacity < 2 * std::min<std::size_t>(expected, 4096)) capacity *= 2;
    Resize(capacity);
  }

  void Add(const Value& value) {
    std::size_t i = Slot(value);
    while (slots_[i].count != 0 && !(slots_[i].value == value)) i = (i + 1) & mask_;
    if (slots_[i].count++ == 0) {
      slots_[i].value = value;
      // At most half full, so that a probe ends within a few slots.
      if (2 * ++distinct_ > slots_.size()) Resize(2 * slots_.size());
    }
  }

  std::size_t distinct() const { return distinct_; }

  // f(value, count) for each distinct value, in no particular order.
  template <typename F>
  void ForEach(F f) const {
    for (const Entry& entry : slots_) {
      if (entry.count != 0) f(entry.value, entry.count);
    }
  }

 private:
  struct Entry {
    Value value{};
    std::size_t count = 0;  // 0: the slot is empty.
  };

  // Fibonacci hashing: the top bits of the product with 2⁶⁴/φ, which depend on every bit
  // (whole numbers, whose low mantissa bits are all 0, spread too).
  std::size_t Slot(const Value& value) const {
    return static_cast<std::size_t>((EqualityBits(value) * 0x9E3779B97F4A7C15ull) >> shift_);
  }

  void Resize(std::size_t capacity) {
    std::vector<Entry> old = std::move(slots_);
    slots_.assign(capacity, Entry{});
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c /= 2) --shift_;
    for (const Entry& entry : old) {
      if (entry.count == 0) continue;
      std::size_t i = Slot(entry.value);
      while (slots_[i].count != 0) i = (i + 1) & mask_;
      slots_[i] = entry;
    }
  }

  std::vector<Entry> slots_;
  std::size_t mask_ = 0;
  int shift_ = 64;
  std::size_t distinct_ = 0;
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_EQUAL_VALUES_H_
