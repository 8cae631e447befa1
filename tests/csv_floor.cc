// The floor for reading a samples CSV: one pass over the file with std::from_chars that keeps
// only the per-axis minimum and maximum, with no validation and no storage. Any real reader
// does more; tests/fit_benchmark.sh compares `ironfit fit` with this.
//
//   csv_floor SAMPLES.csv      prints the rows and the min/max of each axis
#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: csv_floor SAMPLES.csv\n";
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  double lo[3] = {1e300, 1e300, 1e300};
  double hi[3] = {-1e300, -1e300, -1e300};
  const char* p = text.data() + text.find('\n') + 1;  // After the header.
  const char* end = text.data() + text.size();
  long rows = 0;
  while (p < end) {
    for (int k = 0; k < 3; ++k) {
      double v = 0.0;
      p = std::from_chars(p, end, v).ptr + 1;  // Skips the separator or the newline.
      lo[k] = v < lo[k] ? v : lo[k];
      hi[k] = v > hi[k] ? v : hi[k];
    }
    ++rows;
  }
  std::printf("%ld rows; x %g..%g y %g..%g z %g..%g\n", rows, lo[0], hi[0], lo[1], hi[1], lo[2],
              hi[2]);
  return 0;
}
