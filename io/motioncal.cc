// PLACEHOLDER until the MotionCal reader lands: refuses every stream.
#include "io/motioncal.h"

namespace ironfit {

bool LooksLikeMotionCal(std::string_view head) {
  return head.substr(0, 4) == "Raw:" || head.find("\nRaw:") != std::string_view::npos;
}

Status ReadMotionCalText(std::string_view, const std::string& source_name, const SamplesCsvOptions&,
                         SampleTable*) {
  return Status::BadInput(source_name + ": MotionCal streams are not read yet");
}

}  // namespace ironfit
