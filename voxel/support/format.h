#pragma once
// The project's one number formatter: every number written to a file or printed goes through here,
// so that the same value reads the same everywhere (path.csv, transforms.csv, .pvd, .vtp, scene and
// ops-script TOML, .seg.nrrd headers, messages). Locale-independent (std::to_chars).

#include <string>

namespace jointsynth {

/// The shortest decimal text that reads back to exactly `value`; ±0 prints "0".
std::string FormatDouble(double value);
/// The same for a float (shortest text that reads back to the same float).
std::string FormatFloat(float value);
/// FormatDouble, always recognisable as a TOML float: "2" becomes "2.0" (−0 stays "-0.0").
std::string FormatTomlFloat(double value);
/// Fixed-point with exactly `decimals` digits after the point ("%.*f"); "-0.00" prints "0.00".
std::string FormatFixed(double value, int decimals);
/// For progress and messages: `significant` significant digits ("%.*g"), e.g. f=352.72.
std::string FormatShort(double value, int significant = 6);

/// `value` rounded to `decimals` digits after the point, as the double nearest that decimal (so that
/// FormatDouble prints it as written: RoundToDecimals(2.5000000000000004, 1) prints "2.5"). −0 → 0.
/// decimals < 0 returns `value` unchanged.
double RoundToDecimals(double value, int decimals);
/// The digits after the point of FormatDouble(value) (0 for integers; 1e-05 has 5). At most 17.
int DecimalsOf(double value);

}  // namespace jointsynth
