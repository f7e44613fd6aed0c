// The public configuration: INI keys and values, their mapping onto the engine's typed
// configuration, and the one validation both apvt_create and apvt_config_set apply.
#include "cmocka_wrap.hpp"

#include "api/config.hpp"

using namespace apvt;

static void test_config_keys(void **) {
  apvt_config c;
  apvt_config_default(&c);
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "15"), APVT_OK);
  assert_near(c.elevation_mask_deg, 15.0, 0);
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "nan"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "12x"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(&c, "PVT.systems", "C"), APVT_OK);
  assert_int_equal(c.use_gps, 0);
  assert_int_equal(apvt_config_set(&c, "PVT.systems", "G,X"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(&c, "PVT.signal_C", "C6I"), APVT_OK);
  assert_string_equal(c.bds_signals, "C6I");
  assert_int_equal(apvt_config_set(&c, "PVT.signal_C", "L2I"), APVT_ERR_CONFIG);
  assert_int_equal(apvt_config_set(&c, "PVT.no_such_key", "1"), APVT_ERR_CONFIG);
  EngineConfig e;
  std::string why;
  assert_true(engine_config_from(c, e, why));
  assert_near(e.spp.elevation_mask_rad, 15.0 * M_PI / 180, 1e-15);
  assert_int_equal(static_cast<int>(e.spp.bds_codes.size()), 1);
  // INI file: a bad line is reported with file and line number.
  const std::string path = "/tmp/apvt_test_config.ini";
  std::ofstream(path) << "# comment\nPVT.implementation=Aided_PVT\nPVT.max_pdop = 5 ; c\n"
                         "PVT.max_vdop=oops\n";
  char err[256] = "";
  assert_int_equal(apvt_config_load(&c, path.c_str(), err, sizeof err), APVT_ERR_CONFIG);
  assert_near(c.max_pdop, 5.0, 0);
  assert_non_null(std::strstr(err, "apvt_test_config.ini:4:"));
  assert_string_equal(apvt_status_str(APVT_ERR_OUT_OF_ORDER),
                      "epoch is not newer than the previous one");
}

// apvt_create checks every field of the struct a caller filled, with the one validation the
// INI path uses, and apvt_config_check says which field and why.
static void test_create_validates_struct(void **) {
  apvt_config good;
  apvt_config_default(&good);
  char err[256];
  assert_int_equal(apvt_config_check(&good, err, sizeof err), APVT_OK);
  assert_string_equal(err, "");
  struct Case {
    const char *why;  // start of the message
    void (*spoil)(apvt_config &);
  };
  const Case cases[] = {
      // A negative mask takes satellites below the horizon: negative code variances.
      {"PVT.elevation_mask: -5 is outside 0..90", [](apvt_config &c) { c.elevation_mask_deg = -5; }},
      {"PVT.elevation_mask: nan", [](apvt_config &c) { c.elevation_mask_deg = NAN; }},
      {"PVT.elevation_mask: 91", [](apvt_config &c) { c.elevation_mask_deg = 91; }},
      {"PVT.mode: 5 is not", [](apvt_config &c) { c.mode = 5; }},
      {"PVT.mode: -2 is not", [](apvt_config &c) { c.mode = -2; }},
      {"PVT.signal_G: text field without",
       [](apvt_config &c) { std::memset(c.gps_signals, 'C', sizeof c.gps_signals); }},
      {"PVT.dynamics: text field without",
       [](apvt_config &c) { std::memset(c.dynamics, 'x', sizeof c.dynamics); }},
      {"PVT.estimator: 'kalman' is not", [](apvt_config &c) { std::strcpy(c.estimator, "kalman"); }},
      {"PVT.signal_G: 'L1C' is not", [](apvt_config &c) { std::strcpy(c.gps_signals, "L1C"); }},
      {"PVT.systems (use_gps): 2 is not 0 or 1", [](apvt_config &c) { c.use_gps = 2; }},
      {"PVT.raim_fde: -1 is not 0 or 1", [](apvt_config &c) { c.raim_fde = -1; }},
      {"PVT.max_pdop: inf", [](apvt_config &c) { c.max_pdop = INFINITY; }},
      {"PVT.code_sigma_a_m: 0 is outside", [](apvt_config &c) { c.code_sigma_a_m = 0; }},
      {"PVT.systems: no system", [](apvt_config &c) { c.use_gps = c.use_bds = 0; }},
  };
  for (const Case &k : cases) {
    apvt_config c = good;
    k.spoil(c);
    err[0] = 'x';
    assert_int_equal(apvt_config_check(&c, err, sizeof err), APVT_ERR_CONFIG);
    if (std::strncmp(err, k.why, std::strlen(k.why)) != 0) {
      print_error("expected \"%s...\", got \"%s\"\n", k.why, err);
      fail();
    }
    apvt_engine *eng = reinterpret_cast<apvt_engine *>(&c);
    assert_int_equal(apvt_create(&c, &eng), APVT_ERR_CONFIG);
    assert_null(eng);
  }
  // The INI path refuses the same values with the same message.
  apvt_config c = good;
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "-5"), APVT_ERR_CONFIG);
  assert_near(c.elevation_mask_deg, 10.0, 0);
  assert_int_equal(apvt_config_set(&c, "PVT.elevation_mask", "0"), APVT_OK);
  assert_int_equal(apvt_config_check(nullptr, err, sizeof err), APVT_ERR_ARGUMENT);
  assert_int_equal(apvt_config_check(&c, nullptr, 0), APVT_OK);
}

// The README's table of keys: each documented default, set through the INI path, is accepted
// and is the code's default (README, code and validator agree).
static void test_readme_defaults(void **) {
  const char *fixtures = std::getenv("APVT_FIXTURES");
  assert_non_null(fixtures);
  std::ifstream in(std::string(fixtures) + "/../../README.md");
  assert_true(in.good());
  apvt_config def;
  apvt_config_default(&def);
  std::string line;
  int checked = 0;
  const auto ticked = [](const std::string &cell) {
    std::vector<std::string> out;
    size_t a = 0;
    while ((a = cell.find('`', a)) != std::string::npos) {
      const size_t b = cell.find('`', a + 1);
      if (b == std::string::npos) break;
      out.push_back(cell.substr(a + 1, b - a - 1));
      a = b + 1;
    }
    return out;
  };
  while (std::getline(in, line)) {
    if (line.rfind("| `PVT.", 0) != 0) continue;
    const size_t c1 = line.find('|', 1), c2 = line.find('|', c1 + 1);
    const std::vector<std::string> keys = ticked(line.substr(1, c1 - 1));
    const std::vector<std::string> values = ticked(line.substr(c1 + 1, c2 - c1 - 1));
    if (values.size() != keys.size()) continue;  // "measured": no literal default
    for (size_t i = 0; i < keys.size(); ++i) {
      apvt_config c = def;
      // Compared as the engine holds them (degrees to radians and back may move a last bit).
      const auto held = [](const apvt_config &x) {
        EngineConfig e;
        std::string why;
        if (!engine_config_from(x, e, why)) fail();
        return api_config_from(e);
      };
      const apvt_config held_def = held(def);
      if (apvt_config_set(&c, keys[i].c_str(), values[i].c_str()) != APVT_OK ||
          [&] {
            const apvt_config h = held(c);
            return std::memcmp(&h, &held_def, sizeof h) != 0;
          }()) {
        print_error("README default %s=%s: %s\n", keys[i].c_str(), values[i].c_str(),
                    apvt_config_set(&c, keys[i].c_str(), values[i].c_str()) == APVT_OK
                        ? "not the code's default"
                        : "refused");
        fail();
      }
      ++checked;
    }
  }
  assert_true(checked >= 35);
  assert_string_equal(def.gps_signals, "C1C,C1W");
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_config_keys),
      cmocka_unit_test(test_create_validates_struct),
      cmocka_unit_test(test_readme_defaults),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
