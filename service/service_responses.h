// What every route of the calibration service shares: the JSON answers and refusals, the route
// a path belongs to, the checks of a serial number, and text from a client made safe to log.
#ifndef IRONFIT_SERVICE_SERVICE_RESPONSES_H_
#define IRONFIT_SERVICE_SERVICE_RESPONSES_H_

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "common/status.h"
#include "service/calibration_service.h"
#include "service/calibration_store.h"

namespace ironfit {

using Json = nlohmann::ordered_json;

inline constexpr const char* kPostRoute = "/v1/calibrations";
// Messages name the samples as the command line names a file: "request body: line 7: ...".
inline constexpr const char* kBodyName = "request body";

void SendJson(httplib::Response& response, int http_status, const Json& body);
// A refusal that no command-line run has (a route, a header, a limit, storage): {"error": ...}.
void SendError(httplib::Response& response, int http_status, const std::string& message);
// A refusal of what a run of `ironfit fit` would refuse too (a parameter, the samples): the
// HTTP status of its outcome, and the command line's exit status for the same input
// (common/outcome.h), {"error": ..., "exit_status": N}.
void SendRefusal(httplib::Response& response, const Status& status);

// A serial number goes into paths, logs and the database: letters, digits and - _ . : only, so
// that it needs no escaping anywhere (not '+', which a query decodes as a space).
Status CheckDevice(const std::string& device);

// Text from a client, made safe for an answer or a one-line log: control characters and bytes
// that are not UTF-8 as \xNN (common/utf8.h's PrintableUtf8), and at most 200 bytes.
std::string Printable(const std::string& text);

// The route a path belongs to, as a template ("/v1/calibrations/{id}"), or "" for none: one
// place that knows the routes, for the early refusals and for the metrics' labels (never the raw
// path, so that clients cannot create series).
std::string RouteTemplate(const std::string& path);
// "METHOD /route/{template}", with unknown methods and routes as OTHER and other.
std::string RouteOf(const httplib::Request& request);

// A stored calibration as the API answers it: who and when first, then the calibration file
// itself (docs/calibration-format.md), which `ironfit apply` reads as it is.
Status StoredToJson(const StoredCalibration& stored, Json* out);
// The same from the calibration file as a document, for the answer to the POST that stored it:
// its text in stored.calibration_json need not be parsed back.
void StoredToJson(const StoredCalibration& stored, Json calibration, Json* out);
std::string LocationOf(int64_t id);

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_SERVICE_RESPONSES_H_
