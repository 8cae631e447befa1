// The bundled WMM2025 through GeographicLib::MagneticModel, and the parsers of --location and
// --date. GeographicLib throws (GeographicErr, std::exception) on a missing or corrupt model
// and on an invalid date: every call into it is caught here and becomes a Status.
#include "io/field_model.h"

#include <dlfcn.h>
#include <unistd.h>

#include <GeographicLib/MagneticModel.hpp>
#include <GeographicLib/Utility.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <fstream>
#include <string_view>
#include <vector>

#include "io/csv_tokens.h"

namespace ironfit {
namespace {

constexpr char kModelFileName[] = "wmm2025";  // wmm2025.wmm and wmm2025.wmm.cof
// Beyond this the flag's value is a slip (feet, or km given as m), not a place the model or
// any flight reaches; between the model's limits (-1 km..850 km) and this it is evaluated
// with valid = false.
constexpr double kMaxAbsAltitudeM = 1.0e6;

std::vector<std::string> SplitOnCommas(const std::string& text) {
  std::vector<std::string> items(1);
  for (char c : text) {
    if (c == ',') {
      items.emplace_back();
    } else {
      items.back() += c;
    }
  }
  return items;
}

Status LocationError(const std::string& text, const std::string& problem) {
  return Status::BadInput("--location='" + text + "': " + problem +
                          " (give LAT,LON[,ALT_M]: degrees north, degrees east, metres above "
                          "the WGS84 ellipsoid, e.g. --location=52.52,13.40,35)");
}

Status CheckLocation(const std::string& text, const GeoLocation& location) {
  if (!(std::fabs(location.latitude_deg) <= 90.0)) {
    return LocationError(text, "latitude is beyond ±90°");
  }
  if (!(std::fabs(location.longitude_deg) <= 180.0)) {
    return LocationError(text, "longitude is beyond ±180° (west is negative)");
  }
  if (!(std::fabs(location.altitude_m) <= kMaxAbsAltitudeM)) {
    return LocationError(text, "altitude is beyond ±1000 km (it is in metres)");
  }
  return Status::Ok();
}

// The directory holding the running program (/proc/self/exe), "" when it cannot be read.
std::string ExecutableDirectory() {
  std::vector<char> path(4096);
  const ssize_t length = readlink("/proc/self/exe", path.data(), path.size());
  if (length <= 0 || static_cast<std::size_t>(length) >= path.size()) return "";
  const std::string exe(path.data(), static_cast<std::size_t>(length));
  return exe.substr(0, exe.rfind('/'));
}

// The directory of the file this code was linked into: the ironfit binary, or libironfit.so
// in a program that uses the library (a Python interpreter), wherever its prefix was moved;
// "" when the dynamic linker cannot say.
std::string ModuleDirectory() {
  Dl_info info;
  if (dladdr(reinterpret_cast<const void*>(&ModuleDirectory), &info) == 0 ||
      info.dli_fname == nullptr || info.dli_fname[0] != '/') {
    return "";
  }
  const std::string module = info.dli_fname;
  return module.substr(0, module.rfind('/'));
}

bool HasModelFiles(const std::string& directory) {
  const std::string base = directory + "/" + kModelFileName + ".wmm";
  return std::ifstream(base).good() && std::ifstream(base + ".cof").good();
}

// Where the model is looked for, in order (field_model.h).
std::vector<std::string> CandidateDirectories() {
  const char* from_environment = std::getenv("IRONFIT_MAGNETIC_DIR");
  if (from_environment != nullptr && *from_environment != '\0') return {from_environment};
  const std::string exe_directory = ExecutableDirectory();
  // In a program that links libironfit.so, first the library's own model (PREFIX/lib or
  // PREFIX/lib/<multiarch>): the program's directory (/usr/bin for python3) may hold another
  // ironfit's. Then beside a build tree's binary, an installed binary's (PREFIX/bin), then the
  // prefix the build was configured for.
  std::vector<std::string> candidates;
  const std::string module_directory = ModuleDirectory();
  if (!module_directory.empty() && module_directory != exe_directory) {
    candidates.push_back(module_directory + "/../share/ironfit/magnetic");
    candidates.push_back(module_directory + "/../../share/ironfit/magnetic");
  }
  candidates.push_back(exe_directory + "/share/ironfit/magnetic");
  candidates.push_back(exe_directory + "/../share/ironfit/magnetic");
  candidates.push_back(IRONFIT_INSTALLED_MAGNETIC_DIR);
  return candidates;
}

std::string ValidityText(const GeographicLib::MagneticModel& model) {
  char text[96];
  std::snprintf(text, sizeof text, "%.1f–%.1f, %.0f km to %.0f km above the ellipsoid",
                model.MinTime(), model.MaxTime(), model.MinHeight() / 1000.0,
                model.MaxHeight() / 1000.0);
  return text;
}

}  // namespace

Status ParseGeoLocation(const std::string& text, GeoLocation* location) {
  const std::vector<std::string> items = SplitOnCommas(text);
  if (items.size() < 2 || items.size() > 3) {
    return LocationError(text, "needs two or three comma-separated numbers");
  }
  double values[3] = {0, 0, 0};
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (csv::ParseNumber(items[i], false, &values[i]) != csv::NumberError::kNone) {
      return LocationError(text, "'" + items[i] + "' is not a finite number");
    }
  }
  GeoLocation parsed;
  parsed.latitude_deg = values[0];
  parsed.longitude_deg = values[1];
  parsed.altitude_m = values[2];
  const Status status = CheckLocation(text, parsed);
  if (status.ok()) *location = parsed;
  return status;
}

Status ParseModelDate(const std::string& text, ModelDate* date) {
  int year = 0, month = 0, day = 0;
  if (text.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    if (gmtime_r(&now, &utc) == nullptr) return Status::BadInput("--date: no clock to read");
    year = utc.tm_year + 1900;
    month = utc.tm_mon + 1;
    day = utc.tm_mday;
  } else {
    const bool shaped = text.size() == 10 && text[4] == '-' && text[7] == '-' &&
                        text.find_first_not_of("0123456789-") == std::string::npos &&
                        std::sscanf(text.c_str(), "%4d-%2d-%2d", &year, &month, &day) == 3;
    if (!shaped || year < 1900 || year > 2100) {
      return Status::BadInput("--date='" + text +
                              "': give a date YYYY-MM-DD between 1900 and 2100, e.g. 2026-12-15");
    }
  }
  // GeographicLib's calendar (Utility::day) validates the day of the month, leap years
  // included, and counts days for the decimal year.
  try {
    const int day_number = GeographicLib::Utility::day(year, month, day, true);
    const int year_start = GeographicLib::Utility::day(year);
    const int days_in_year = GeographicLib::Utility::day(year + 1) - year_start;
    // 00:00 UTC of the day, as NOAA's WMM software (MAG_DateToYear) and GeographicLib's
    // Utility::fractionalyear count: 2025-01-01 is 2025.0, 2028-07-02 (a leap year) 2028.5.
    date->year = year + static_cast<double>(day_number - year_start) / days_in_year;
  } catch (const std::exception&) {
    return Status::BadInput("--date='" + text + "' is not a calendar date");
  }
  char iso[16];
  std::snprintf(iso, sizeof iso, "%04d-%02d-%02d", year, month, day);
  date->iso = iso;
  return Status::Ok();
}

std::string MagneticModelDirectory() {
  const std::vector<std::string> candidates = CandidateDirectories();
  for (const std::string& directory : candidates) {
    if (HasModelFiles(directory)) return directory;
  }
  return candidates.front();
}

Status EvaluateFieldModel(const GeoLocation& location, const ModelDate& date, ModelField* field) {
  // Longitudes wrap (NOAA's test values use 240° for 120° W); latitudes and heights do not.
  if (!(std::fabs(location.latitude_deg) <= 90.0 && std::isfinite(location.longitude_deg) &&
        std::fabs(location.altitude_m) <= kMaxAbsAltitudeM)) {
    return Status::BadInput("the location is not a place: latitude " +
                            std::to_string(location.latitude_deg) + "°, longitude " +
                            std::to_string(location.longitude_deg) + "°, altitude " +
                            std::to_string(location.altitude_m) + " m");
  }
  if (!std::isfinite(date.year)) return Status::BadInput("--date: not a date");
  const std::string directory = MagneticModelDirectory();
  if (!HasModelFiles(directory)) {
    std::string searched;
    for (const std::string& candidate : CandidateDirectories()) {
      searched += (searched.empty() ? "" : " or ") + candidate;
    }
    return Status::Unavailable(std::string("the magnetic model (") + kModelFileName +
                               ".wmm, .wmm.cof) is not in " + searched +
                               " (set IRONFIT_MAGNETIC_DIR to its directory)");
  }
  try {
    const GeographicLib::MagneticModel model(kModelFileName, directory);
    double east_nt = 0, north_nt = 0, up_nt = 0;
    model(date.year, location.latitude_deg, location.longitude_deg, location.altitude_m, east_nt,
          north_nt, up_nt);
    double horizontal_nt = 0, total_nt = 0, declination_deg = 0, inclination_deg = 0;
    GeographicLib::MagneticModel::FieldComponents(east_nt, north_nt, up_nt, horizontal_nt, total_nt,
                                                  declination_deg, inclination_deg);
    ModelField result;
    result.model = model.MagneticModelName();
    result.date = date;
    result.valid = date.year >= model.MinTime() && date.year <= model.MaxTime() &&
                   location.altitude_m >= model.MinHeight() &&
                   location.altitude_m <= model.MaxHeight();
    result.validity = ValidityText(model);
    result.north_ut = north_nt / 1000.0;
    result.east_ut = east_nt / 1000.0;
    result.down_ut = -up_nt / 1000.0;  // GeographicLib's third component is up.
    result.horizontal_ut = horizontal_nt / 1000.0;
    result.total_ut = total_nt / 1000.0;
    result.inclination_deg = inclination_deg;
    result.declination_deg = declination_deg;
    *field = result;
    return Status::Ok();
  } catch (const std::exception& error) {
    return Status::Unavailable("cannot read the magnetic model in " + directory + ": " +
                               error.what());
  }
}

Status EvaluateFieldModelAt(const std::string& location_text, const std::string& date_text,
                            GeoLocation* location, ModelField* field) {
  Status status = ParseGeoLocation(location_text, location);
  ModelDate date;
  if (status.ok()) status = ParseModelDate(date_text, &date);
  if (status.ok()) status = EvaluateFieldModel(*location, date, field);
  return status;
}

}  // namespace ironfit
