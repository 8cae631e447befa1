// What the fuzz targets check beyond "no crash", shared by all of them.
//
// FUZZ_CHECK aborts with the failed condition, so that libFuzzer saves the input like any crash
// (an invariant that does not hold is a bug even when nothing overflows). The text checks are
// what a document must satisfy whatever the input held: XML and terminals want no raw control
// bytes, nlohmann::json and XML want valid UTF-8. Valid means the project's one rule, IsUtf8
// (common/utf8.h, tested on its own in tests/utf8_test.cc): every string of every output,
// messages included, holds it.
#ifndef IRONFIT_FUZZ_FUZZ_CHECKS_H_
#define IRONFIT_FUZZ_FUZZ_CHECKS_H_

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "common/outcome.h"
#include "common/status.h"
#include "common/utf8.h"
#include "sensors/sensor_chain.h"

#define FUZZ_CHECK(condition)                                                                 \
  do {                                                                                        \
    if (!(condition)) {                                                                       \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (0)

namespace ironfit {
namespace fuzz {

// The sensor of a fuzz input's option byte, two bits of it: generic (any finite value), AK8963
// 16-bit, AK8963 14-bit with ASA 176,178,165, or LIS2MDL, as `ironfit fit --sensor` asks for them.
inline SensorOptions SensorFromBits(uint8_t two_bits) {
  SensorOptions sensor;
  switch (two_bits & 3) {
    case 0:
      break;
    case 1:
      sensor.model = SensorModel::kAk8963;
      break;
    case 2:
      sensor.model = SensorModel::kAk8963;
      sensor.ak8963_bits = 14;
      sensor.asa = {176, 178, 165};
      break;
    case 3:
      sensor.model = SensorModel::kLis2mdl;
      break;
  }
  return sensor;
}

// True when text holds no C0 control byte other than tab and newline, and no DEL: what may go
// to a terminal or into XML as it is.
inline bool HasNoControlBytes(std::string_view text) {
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t' && c != '\n') || c == 0x7F) return false;
  }
  return true;
}

// A failure is one of the documented codes with a message that a terminal and a JSON answer
// can carry; kOk carries none.
inline void CheckStatus(const Status& status) {
  if (status.ok()) {
    FUZZ_CHECK(status.message().empty());
    return;
  }
  FUZZ_CHECK(status.code() == Status::Code::kBadInput ||
             status.code() == Status::Code::kUndetermined);
  FUZZ_CHECK(!status.message().empty());
  FUZZ_CHECK(IsUtf8(status.message()));
  FUZZ_CHECK(ExitStatus(OutcomeOf(status)) == 2 || ExitStatus(OutcomeOf(status)) == 3);
}

// Text for a terminal: UTF-8 without control bytes.
inline void CheckTerminalText(std::string_view text) {
  FUZZ_CHECK(IsUtf8(text));
  FUZZ_CHECK(HasNoControlBytes(text));
}

// `text`, written from `document`, holds every string of it byte for byte: it is UTF-8, dump()
// with its default (throwing on a string that is not UTF-8) writes the document too, and both
// parse to the same. A writer that replaced or escaped bytes fails this.
inline void CheckJsonHoldsTheDocument(const nlohmann::ordered_json& document,
                                      const std::string& text) {
  FUZZ_CHECK(IsUtf8(text));
  std::string dumped;
  bool dumps = true;
  try {
    dumped = document.dump();
  } catch (const nlohmann::ordered_json::type_error&) {
    dumps = false;
  }
  FUZZ_CHECK(dumps);
  // Both parsed: the layout is the writer's own, and dump() writes a number that is not finite
  // as null, so the document itself may hold what its text does not.
  FUZZ_CHECK(nlohmann::ordered_json::parse(text) == nlohmann::ordered_json::parse(dumped));
}

}  // namespace fuzz
}  // namespace ironfit

#endif  // IRONFIT_FUZZ_FUZZ_CHECKS_H_
