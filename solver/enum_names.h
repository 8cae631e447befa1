// One table of names per enum (the values of --model, --loss, --coverage): the name of a value
// and the value of a name come from the same table, so that adding a value is one line and the
// two directions cannot disagree. Hand-written because none of the project's libraries maps
// enums to strings (nlohmann-json's NLOHMANN_JSON_SERIALIZE_ENUM works only through JSON).
#ifndef IRONFIT_SOLVER_ENUM_NAMES_H_
#define IRONFIT_SOLVER_ENUM_NAMES_H_

#include <cstddef>
#include <string>

namespace ironfit {

template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

// The name of value; the table's first name (its default) for a value not in it.
template <typename Enum, std::size_t N>
std::string NameOf(const EnumName<Enum> (&table)[N], Enum value) {
  for (const EnumName<Enum>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return table[0].name;
}

// The value named name; false, and *value untouched, when no entry has that name.
template <typename Enum, std::size_t N>
bool ValueOf(const EnumName<Enum> (&table)[N], const std::string& name, Enum* value) {
  for (const EnumName<Enum>& entry : table) {
    if (name == entry.name) {
      *value = entry.value;
      return true;
    }
  }
  return false;
}

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ENUM_NAMES_H_
