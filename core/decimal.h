// parseDecimal: the one reading of a number typed as text (YAML scalars, CLI values), and
// formatGeneral, the writing of one in an error message.
#pragma once

#include <optional>
#include <string>

namespace kpmp {

/// `text` as a plain decimal number — an optional sign, digits with an optional point, an
/// optional exponent (YAML 1.2's core float, XML Schema's double) — or nothing. strtod alone
/// also reads hex floats ("0x1p-2"), "inf", "nan" and "infinity", and rounds a magnitude too
/// small for a double to 0 or to a denormal: none of those is accepted.
std::optional<double> parseDecimal(const std::string& text);

/// `value` in printf's %g: a value far out of range (1e300, 1e30) in fixed notation would print
/// hundreds of digits.
std::string formatGeneral(double value);

}  // namespace kpmp
