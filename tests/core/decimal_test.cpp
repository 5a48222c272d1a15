#include <catch2/catch.hpp>

#include "core/decimal.h"

using namespace kpmp;

TEST_CASE("parseDecimal reads YAML's decimal spellings", "[decimal]") {
  CHECK(parseDecimal("0.3") == 0.3);
  CHECK(parseDecimal("-2") == -2.0);
  CHECK(parseDecimal("+.5") == 0.5);
  CHECK(parseDecimal("5.") == 5.0);
  CHECK(parseDecimal("1e-3") == 1e-3);
  CHECK(parseDecimal("2.5E+2") == 250.0);
  CHECK(parseDecimal("-0") == 0.0);
}

TEST_CASE("parseDecimal refuses what strtod reads beyond decimals, and magnitudes a double cannot hold",
          "[decimal]") {
  for (const char* bad : {"0x1p-2", "0x10", "inf", "-infinity", "nan", "nan(1)", " 1", "1 ", "", ".", "-", "e5",
                          "1e", "1e+", "1.2.3", "1,5", "1e-5000", "1e-320", "1e400", "-1e400"}) {
    INFO("'" << bad << "'");
    CHECK_FALSE(parseDecimal(bad).has_value());
  }
}
