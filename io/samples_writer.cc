#include "io/samples_writer.h"

#include <charconv>
#include <cmath>

namespace ironfit {

// Numbers and the header "x,y,z" only: ASCII, so UTF-8 whatever the values.
std::string SamplesToCsv(const std::vector<Eigen::Vector3d>& values, bool integers) {
  std::string text = "x,y,z\n";
  text.reserve(text.size() + values.size() * (integers ? 20 : 40));
  char buffer[64];
  for (const Eigen::Vector3d& v : values) {
    for (int k = 0; k < 3; ++k) {
      // to_chars: locale-free and several times faster than a stream, for 10-million-row files.
      const auto result = integers ? std::to_chars(buffer, buffer + sizeof(buffer),
                                                   static_cast<long long>(std::llround(v[k])))
                                   : std::to_chars(buffer, buffer + sizeof(buffer), v[k],
                                                   std::chars_format::fixed, 6);
      text.append(buffer, result.ptr);
      text.push_back(k < 2 ? ',' : '\n');
    }
  }
  return text;
}

}  // namespace ironfit
