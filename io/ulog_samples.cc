// PLACEHOLDER until the ULog reader lands: refuses every log.
#include "io/ulog_samples.h"

namespace ironfit {

bool LooksLikeUlog(std::string_view head) {
  static constexpr char kMagic[] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
  return head.substr(0, sizeof(kMagic)) == std::string_view(kMagic, sizeof(kMagic));
}

Status ReadUlogSamples(std::string_view, const std::string& source_name, const SamplesCsvOptions&,
                       SampleTable*) {
  return Status::BadInput(source_name + ": ULog files are not read yet");
}

}  // namespace ironfit
