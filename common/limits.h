// Limits that every layer applies to the same quantity, stated once.
#ifndef IRONFIT_COMMON_LIMITS_H_
#define IRONFIT_COMMON_LIMITS_H_

namespace ironfit {

// No magnetometer reads 1e8 µT (Earth's field is 25-65 µT; the strongest chips saturate near
// 1e4 µT). Beyond it a value is a unit mistake or garbage, and its square would lose the
// precision the fit needs, so samples, the calibration file's offset and radius, and
// --field_ut are all refused above it.
inline constexpr double kMaxFieldUt = 1e8;
// The limit as messages print it.
inline constexpr const char kMaxFieldText[] = "1e8 µT";

}  // namespace ironfit

#endif  // IRONFIT_COMMON_LIMITS_H_
