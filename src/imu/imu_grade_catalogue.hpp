#pragma once
// Internal: the built-in grade texts (defined in imu_grade_catalogue.cpp).

#include <span>

namespace navmc::detail {

struct BuiltinImuGrade {
  const char* name;  // must equal the `name` key of the text
  const char* text;  // grade-file TOML
};

/// The built-in grades in catalogue order.
std::span<const BuiltinImuGrade> builtin_imu_grades();

}  // namespace navmc::detail
