// The solution CSV writer: every number as printf's "%.Nf" writes it (the day files' rows
// are compared byte for byte between versions), absent values empty, the column count fixed.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "cmocka_wrap.hpp"
#include "experiment/solution_csv.hpp"

using namespace apvt;

namespace {

std::string ref(double v, int prec) {
  if (!std::isfinite(v)) return "";
  char b[400];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string field(const std::string &row, int index) {
  size_t at = 0;
  for (int i = 0; i < index; ++i) at = row.find(',', at) + 1;
  const size_t end = row.find(',', at);
  return row.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

}  // namespace

static void test_numbers_as_printf(void **) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> mag(-12, 8);
  const double special[] = {0.0,     -0.0,     -4e-5,  4.9999e-5, 0.00005, 0.00015, 1e300,
                            -1e-300, 2.5e-4,   1234.5, -0.5e-3,   kNaN,    INFINITY};
  // Past 4000: values next to a half in the last printed digit of 3, 4 or 9 decimals (n + 0.5
  // scaled, whose binary value lies just above or below the half), the writer's hard case.
  std::uniform_int_distribution<int64_t> whole(0, 99999999999);
  const double scale[] = {1e3, 1e4, 1e9};
  for (int i = 0; i < 200000; ++i) {
    const double v =
        i < 13     ? special[i]
        : i < 4000 ? ((rng() & 1) ? -1 : 1) * std::pow(10.0, mag(rng)) *
                         std::uniform_real_distribution<double>(1, 10)(rng)
                   : ((rng() & 1) ? -1 : 1) *
                         (static_cast<double>(whole(rng) >> (rng() % 40)) + 0.5 +
                          std::uniform_real_distribution<double>(-0.02, 0.02)(rng)) /
                         scale[i % 3];
    csv::Record r;
    r.time.week = 2112;
    r.time.tow_s = 345600.0005 + i;
    r.position_m = Eigen::Vector3d(v, -v, v * 1e3);
    r.lat_deg = v;
    r.chi2 = v;
    r.clock_drift_mps = v;
    r.sats = "G05 G12";
    const std::string row = csv::format_row(r);
    assert_string_equal(field(row, 0).c_str(), "2112");
    assert_string_equal(field(row, 1).c_str(), ref(r.time.tow_s, 3).c_str());
    assert_string_equal(field(row, 2).c_str(), ref(v, 4).c_str());
    assert_string_equal(field(row, 3).c_str(), ref(-v, 4).c_str());
    assert_string_equal(field(row, 4).c_str(), ref(v * 1e3, 4).c_str());
    assert_string_equal(field(row, 5).c_str(), ref(v, 9).c_str());
    assert_string_equal(field(row, 18).c_str(), ref(v, 3).c_str());
    assert_string_equal(field(row, 28).c_str(), "G05 G12");
    assert_string_equal(field(row, 32).c_str(), ref(v, 4).c_str());
  }
}

static void test_columns_and_absent_values(void **) {
  csv::Record r;  // nothing solved: NaN everywhere, window -1
  const std::string row = csv::format_row(r);
  size_t commas = 0;
  for (char c : row) commas += c == ',';
  assert_int_equal(commas + 1, csv::kColumnCount);
  assert_string_equal(field(row, 2).c_str(), "");
  assert_string_equal(field(row, 9).c_str(), "NONE");
  assert_string_equal(field(row, 27).c_str(), "");
  assert_string_equal(field(row, 32).c_str(), "");
  r.window = 3;
  assert_string_equal(field(csv::format_row(r), 27).c_str(), "3");
}

int main() {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_numbers_as_printf),
                                     cmocka_unit_test(test_columns_and_absent_values)};
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
