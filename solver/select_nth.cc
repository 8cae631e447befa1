#include "solver/select_nth.h"

#include <algorithm>
#include <cstddef>
#include <utility>

namespace ironfit {
namespace {

// Ranges this short are sorted: insertion sort beats another partition there.
constexpr std::ptrdiff_t kSortBelow = 24;

// The median of *a, *b, *c moved to *c, the pivot's place for the partition; true when two of
// them are equal, a sign that the pivot's value repeats.
bool MedianOfThreeToLast(double* a, double* b, double* c) {
  if (*b < *a) std::swap(*a, *b);
  if (*c < *b) std::swap(*b, *c);  // *c is now the largest.
  if (*b < *a) std::swap(*a, *b);  // *b is now the median.
  const bool repeats = *a == *b || *b == *c;
  std::swap(*b, *c);
  return repeats;
}

// Moves the values of [first, last) for which goes_first(value) to the front, in one pass
// without branches: each value is swapped with the first of the others, whose end advances by
// the comparison's 0 or 1. Returns the end of those that went first.
template <typename GoesFirst>
double* PartitionWithoutBranches(double* first, double* last, GoesFirst goes_first) {
  double* end = first;
  for (double* p = first; p < last; ++p) {
    const double value = *p;
    const bool moves = goes_first(value);
    *p = *end;
    *end = value;
    end += moves;
  }
  return end;
}

}  // namespace

void SelectNth(double* first, double* nth, double* last) {
  if (last - first < 2 || nth < first || nth >= last) return;
  // Each partition should about halve the range; twice the halvings a good sequence needs and the
  // pivots have fallen badly: std::nth_element (introselect) is linear in the worst case.
  int partitions_left = 2;
  for (std::ptrdiff_t n = last - first; n > 1; n /= 2) partitions_left += 2;
  while (last - first >= kSortBelow) {
    if (--partitions_left < 0) {
      std::nth_element(first, nth, last);
      return;
    }
    double* pivot_at = last - 1;
    const bool repeats = MedianOfThreeToLast(first, first + (last - first) / 2, pivot_at);
    const double pivot = *pivot_at;
    // [first, less) < pivot, then the pivot itself at less.
    double* less =
        PartitionWithoutBranches(first, pivot_at, [pivot](double v) { return v < pivot; });
    std::swap(*less, *pivot_at);
    if (nth < less) {
      last = less;
      continue;
    }
    if (!repeats) {  // Most likely no value equal to the pivot to gather: one pass saved.
      if (nth == less) return;
      first = less + 1;
      continue;
    }
    // Values equal to the pivot gathered after it, so that many equal values (a quantised
    // sensor's residuals) leave the range at once instead of one pass each.
    double* equal_end =
        PartitionWithoutBranches(less + 1, last, [pivot](double v) { return !(pivot < v); });
    if (nth < equal_end) return;  // *nth == pivot, with lesser values before and greater after.
    first = equal_end;
  }
  // Insertion sort of the short rest.
  for (double* i = first + 1; i < last; ++i) {
    const double value = *i;
    double* j = i;
    for (; j > first && value < *(j - 1); --j) *j = *(j - 1);
    *j = value;
  }
}

}  // namespace ironfit
