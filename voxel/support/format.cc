#include "voxel/support/format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace jointsynth {

std::string FormatDouble(double value) {
  if (value == 0) return "0";  // also for −0
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, r.ptr);
}

std::string FormatFloat(float value) {
  if (value == 0) return "0";
  char buffer[48];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, r.ptr);
}

std::string FormatTomlFloat(double value) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string s(buffer, r.ptr);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";  // 'n': inf, nan
  return s;
}

std::string FormatFixed(double value, int decimals) {
  char buffer[400];
  std::snprintf(buffer, sizeof buffer, "%.*f", std::clamp(decimals, 0, 40), value);
  std::string s(buffer);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string FormatShort(double value, int significant) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", std::clamp(significant, 1, 17), value);
  std::string s(buffer);
  if (s == "-0") s = "0";
  return s;
}

double RoundToDecimals(double value, int decimals) {
  if (decimals < 0 || !std::isfinite(value)) return value;
  // Through text, so that the result is the double nearest the decimal (strtod rounds correctly).
  const double rounded = std::strtod(FormatFixed(value, std::min(decimals, 30)).c_str(), nullptr);
  return rounded == 0 ? 0.0 : rounded;
}

int DecimalsOf(double value) {
  if (!std::isfinite(value) || value == 0) return 0;
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  const std::string s(buffer, r.ptr);
  const size_t e = s.find('e');
  const std::string mantissa = s.substr(0, e);
  const size_t dot = mantissa.find('.');
  int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  if (e != std::string::npos) decimals -= std::atoi(s.c_str() + e + 1);
  return std::clamp(decimals, 0, 17);
}

}  // namespace jointsynth
