// SelectNth: std::nth_element for doubles, without its branches. The fit reads medians and
// percentiles of a few thousand values some thirty times per calibration (noise steps, loss
// scales, the robust start's bands, percentile windows); std::nth_element's partition branches
// on each comparison, and on data that are not the same from call to call half of those branches
// are mispredicted: it took a third of a 2,000-sample calibration's time for a tenth of its
// instructions. Here each partition pass moves every value unconditionally and advances by the
// comparison's result (0 or 1), which the processor does not have to guess: about five times as
// fast on 2,000 values (tests/select_nth_test.cc checks it against std::nth_element).
#ifndef IRONFIT_SOLVER_SELECT_NTH_H_
#define IRONFIT_SOLVER_SELECT_NTH_H_

#include <vector>

namespace ironfit {

// Rearranges [first, last) so that *nth is the value that would be there if it were sorted, every
// value before it is not greater and every value after it is not less: std::nth_element's
// contract. Values must not be NaN (as for std::nth_element, whose order they would break).
// Linear on average; where its pivots keep falling badly (a sequence built against it) it hands
// the rest to std::nth_element, so it is never quadratic.
void SelectNth(double* first, double* nth, double* last);

inline void SelectNth(std::vector<double>::iterator first, std::vector<double>::iterator nth,
                      std::vector<double>::iterator last) {
  if (first == last) return;
  SelectNth(&*first, &*first + (nth - first), &*first + (last - first));
}

// The value of 0-based rank `rank` among `values`, which are reordered (rank < size).
inline double SelectValue(std::vector<double>* values, std::size_t rank) {
  SelectNth(values->begin(), values->begin() + rank, values->end());
  return (*values)[rank];
}

// The median of a copy: the value of rank n/2 (the upper of the two middle ones); 0 for none.
inline double Median(std::vector<double> values) {
  return values.empty() ? 0.0 : SelectValue(&values, values.size() / 2);
}

// SelectNth at two ranks, low_nth ≤ high_nth: the second among the values after the first only,
// which the first leaves all not less than it (for a percentile window or trimmed extremes, a
// short tail instead of the whole range again).
inline void SelectTwo(std::vector<double>::iterator first, std::vector<double>::iterator low_nth,
                      std::vector<double>::iterator high_nth, std::vector<double>::iterator last) {
  SelectNth(first, low_nth, last);
  if (high_nth > low_nth) SelectNth(low_nth + 1, high_nth, last);
}

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_SELECT_NTH_H_
