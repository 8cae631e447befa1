// SelectNth against std::nth_element: the same value at nth and the same partition around it, on
// random values, on values with many ties (a quantised sensor's), and on the orders that defeat a
// median-of-three pivot, where it must still finish (the fallback to std::nth_element).
#include "solver/select_nth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace ironfit {
namespace {

// Checks SelectNth on `values` at every rank in `ranks` against the sorted values.
void ExpectSelects(const std::vector<double>& values, const std::vector<std::size_t>& ranks,
                   const char* what) {
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  for (const std::size_t rank : ranks) {
    std::vector<double> selected = values;
    SelectNth(selected.begin(), selected.begin() + rank, selected.end());
    ASSERT_EQ(selected[rank], sorted[rank]) << what << ", n " << values.size() << ", rank " << rank;
    for (std::size_t i = 0; i < rank; ++i) {
      ASSERT_LE(selected[i], selected[rank]) << what << ", rank " << rank << ", before at " << i;
    }
    for (std::size_t i = rank + 1; i < selected.size(); ++i) {
      ASSERT_GE(selected[i], selected[rank]) << what << ", rank " << rank << ", after at " << i;
    }
    std::vector<double> resorted = selected;
    std::sort(resorted.begin(), resorted.end());
    ASSERT_EQ(resorted, sorted) << what << ": the values themselves changed";
  }
}

std::vector<std::size_t> SomeRanks(std::size_t n) {
  if (n == 0) return {};
  return {0, n / 20, n / 10, n / 2, n - 1 - n / 10, n - 1};
}

TEST(SelectNthTest, RandomValuesAtEveryRankOfSmallRanges) {
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  for (std::size_t n = 1; n <= 80; ++n) {
    std::vector<double> values(n);
    for (double& v : values) v = normal(random);
    std::vector<std::size_t> ranks(n);
    for (std::size_t r = 0; r < n; ++r) ranks[r] = r;
    ExpectSelects(values, ranks, "random");
  }
}

TEST(SelectNthTest, RandomAndTiedValuesOfTheSizesTheFitUses) {
  std::mt19937 random(11);
  std::normal_distribution<double> normal;
  for (const std::size_t n : {200, 1000, 2000, 20000}) {
    std::vector<double> values(n), tied(n), few(n);
    for (std::size_t i = 0; i < n; ++i) {
      values[i] = std::abs(normal(random));
      tied[i] = std::round(values[i] * 3.0) / 2.0;  // A few dozen distinct values.
      few[i] = static_cast<double>(i % 3);          // Three.
    }
    ExpectSelects(values, SomeRanks(n), "random");
    ExpectSelects(tied, SomeRanks(n), "tied");
    ExpectSelects(few, SomeRanks(n), "three values");
    ExpectSelects(std::vector<double>(n, 4.5), SomeRanks(n), "all equal");
  }
}

TEST(SelectNthTest, OrdersThatDefeatAMedianOfThreeStillFinish) {
  const std::size_t n = 100000;
  std::vector<double> ascending(n), descending(n), organ_pipe(n), median_of_3_killer(n);
  for (std::size_t i = 0; i < n; ++i) {
    ascending[i] = static_cast<double>(i);
    descending[i] = static_cast<double>(n - i);
    organ_pipe[i] = static_cast<double>(std::min(i, n - 1 - i));
  }
  // Musser's sequence against median-of-three: the pivot is always near the smallest.
  const std::size_t k = n / 2;
  for (std::size_t i = 0; i < k; ++i) {
    median_of_3_killer[i] = static_cast<double>(i % 2 == 0 ? i + 1 : k + i);
    median_of_3_killer[k + i] = static_cast<double>(2 * (i + 1));
  }
  ExpectSelects(ascending, SomeRanks(n), "ascending");
  ExpectSelects(descending, SomeRanks(n), "descending");
  ExpectSelects(organ_pipe, SomeRanks(n), "organ pipe");
  ExpectSelects(median_of_3_killer, SomeRanks(n), "median-of-3 killer");
}

}  // namespace
}  // namespace ironfit
