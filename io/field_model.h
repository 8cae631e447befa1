// The Earth's main field from the bundled World Magnetic Model (WMM2025): the place and date
// flags' parsers and the field's north, east and down components at a place on a date.
//
// GeographicLib::MagneticModel evaluates the model (Debian libgeographiclib-dev), from the
// files the build converts out of NOAA's WMM.COF (data/wmm_to_geographiclib.cc, data/README.md).
// The model directory at run time: $IRONFIT_MAGNETIC_DIR if set, else, in a program using
// libironfit.so, <its directory>/../share or /../../share/ironfit/magnetic (its own model, even
// from a moved prefix), else <directory of the executable>/share/ironfit/magnetic (the build
// tree), else <directory of the executable>/../share/ironfit/magnetic (an installed binary),
// else the install prefix's compiled in.
#ifndef IRONFIT_IO_FIELD_MODEL_H_
#define IRONFIT_IO_FIELD_MODEL_H_

#include <string>

#include "common/status.h"

namespace ironfit {

// A place: geodetic latitude and longitude on the WGS84 ellipsoid, height above it.
struct GeoLocation {
  double latitude_deg = 0;   // North positive, -90..90.
  double longitude_deg = 0;  // East positive, -180..180.
  double altitude_m = 0;     // Above the WGS84 ellipsoid (not the geoid: at most ~100 m apart).
};

// "LAT,LON[,ALT_M]": degrees north and east, metres above the WGS84 ellipsoid. BadInput with a
// message naming the flag's problem (not numbers, latitude beyond ±90, longitude beyond ±180,
// an altitude beyond what any magnetic model covers).
Status ParseGeoLocation(const std::string& text, GeoLocation* location);

// A date for the model: its ISO text and the decimal year the model is evaluated at
// (the year plus the fraction of it elapsed at 00:00 UTC of that day: 2026-12-15 -> 2026.953).
struct ModelDate {
  std::string iso;  // "2026-12-15"
  double year = 0;  // 2026.953...
};

// "YYYY-MM-DD" (a real calendar date, years 1900..2100); "" = today (UTC). BadInput otherwise.
Status ParseModelDate(const std::string& text, ModelDate* date);

// The model's field at a place on a date. Components in the local north-east-down frame
// (the frame a compass heading and the dip are defined in).
struct ModelField {
  std::string model;  // "WMM2025"
  ModelDate date;
  bool valid = false;    // date and altitude within the model's validity
  std::string validity;  // human text of the validity interval, e.g. "2025.0–2030.0"
  double north_ut = 0, east_ut = 0, down_ut = 0, total_ut = 0;
  double horizontal_ut = 0;                         // sqrt(north² + east²)
  double inclination_deg = 0, declination_deg = 0;  // dip (down positive), east of true north
};

// The bundled WMM2025 at `location` on `date`. Unavailable (exit 1: the installation, not the
// user's input) when the model files cannot be found or read; the message names the directory
// searched. A date or altitude outside the model's validity is evaluated all the same (the
// model extrapolates) with valid = false. Any finite longitude (240 is -120); BadInput for a
// latitude beyond ±90°, an altitude beyond ±1000 km or a value that is not finite.
Status EvaluateFieldModel(const GeoLocation& location, const ModelDate& date, ModelField* field);

// The directory EvaluateFieldModel reads the model from (the search above), for messages.
std::string MagneticModelDirectory();

// The three steps at once, for the flags --location and --date as given (date "" = today):
// ParseGeoLocation, ParseModelDate, EvaluateFieldModel; the place parsed in *location.
Status EvaluateFieldModelAt(const std::string& location_text, const std::string& date_text,
                            GeoLocation* location, ModelField* field);

}  // namespace ironfit

#endif  // IRONFIT_IO_FIELD_MODEL_H_
