#include "formats/rinex_write.hpp"

#include <cmath>
#include <cstdarg>
#include <cstring>

namespace apvt {

namespace {

// A header line: the content padded to 60 columns, then the label.
void header_line(std::FILE *f, const std::string &content, const char *label) {
  std::fprintf(f, "%-60.60s%-20s\n", content.c_str(), label);
}

std::string fmt(const char *format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char *format, ...) {
  char b[256];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(b, sizeof b, format, ap);
  va_end(ap);
  return b;
}

void pgm_line(std::FILE *f) {
  header_line(f, fmt("%-20s%-20s%-20s", "apvt", "apvt", "19800106 000000 GPS"),
              "PGM / RUN BY / DATE");
}

// A D19.12 field as RINEX 3 writes it (E exponent, which every reader takes).
std::string d19(double v) {
  if (!std::isfinite(v)) v = 0.0;
  return fmt("%19.12E", v);
}

bool closed_ok(std::FILE *f, const std::string &path, std::string &err) {
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    err = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace

RinexObsWriter::~RinexObsWriter() {
  if (f_) std::fclose(f_);
}

bool RinexObsWriter::open(const std::string &path, const ObsWriterHeader &h, std::string &err) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) {
    err = path + ": cannot write";
    return false;
  }
  path_ = path;
  h_ = h;
  const char sys_of_file = h.obs_types.size() == 1
                               ? sys_letter(h.obs_types.begin()->first)
                               : 'M';
  header_line(f_, fmt("%9.2f%11s%-20s%c", 3.04, "", "OBSERVATION DATA", sys_of_file),
              "RINEX VERSION / TYPE");
  pgm_line(f_);
  header_line(f_, h.marker_name, "MARKER NAME");
  header_line(f_, fmt("%-20s%-40s", "simulated", "apvt"), "OBSERVER / AGENCY");
  header_line(f_, fmt("%-20s%-20s%-20s", "0", h.receiver.c_str(), "1"), "REC # / TYPE / VERS");
  header_line(f_, fmt("%-20s%-20s", "0", "SIMULATED NONE"), "ANT # / TYPE");
  header_line(f_,
              fmt("%14.4f%14.4f%14.4f", h.approx_position_m.x(), h.approx_position_m.y(),
                  h.approx_position_m.z()),
              "APPROX POSITION XYZ");
  header_line(f_, fmt("%14.4f%14.4f%14.4f", 0.0, 0.0, 0.0), "ANTENNA: DELTA H/E/N");
  for (const auto &kv : h.obs_types) {
    const std::vector<std::string> &codes = kv.second;
    std::string line = fmt("%c  %3zu", sys_letter(kv.first), codes.size());
    for (size_t i = 0; i < codes.size(); ++i) {
      if (i > 0 && i % 13 == 0) {
        header_line(f_, line, "SYS / # / OBS TYPES");
        line = "      ";
      }
      line += " " + codes[i];
    }
    header_line(f_, line, "SYS / # / OBS TYPES");
  }
  header_line(f_, fmt("%10.3f", h.interval_s), "INTERVAL");
  const CivilTime c = civil_from_gps(h.first_epoch);
  header_line(f_,
              fmt("%6d%6d%6d%6d%6d%13.7f%5s%3s", c.year, c.month, c.day, c.hour, c.minute,
                  c.second, "", "GPS"),
              "TIME OF FIRST OBS");
  header_line(f_, "", "END OF HEADER");
  return std::ferror(f_) == 0;
}

bool RinexObsWriter::write(const ObsEpoch &e) {
  if (!f_) return false;
  // Round the time tag to the 1e-7 s of the format first, so 59.99999999 s prints as 00.
  const GpsTime t{e.time.week, std::round(e.time.tow_s * 1e7) / 1e7};
  const CivilTime c = civil_from_gps(t);
  std::vector<const SatObs *> sats;
  for (const SatObs &so : e.sats)
    if (h_.obs_types.count(so.sat.sys)) sats.push_back(&so);
  std::fprintf(f_, "> %4d %02d %02d %02d %02d%11.7f  %d%3zu\n", c.year, c.month, c.day, c.hour,
               c.minute, c.second, e.flag, sats.size());
  for (const SatObs *so : sats) {
    std::fprintf(f_, "%c%02d", sys_letter(so->sat.sys), so->sat.prn);
    for (const std::string &code : h_.obs_types.at(so->sat.sys)) {
      const ObsValue *v = nullptr;
      for (const ObsValue &x : so->values)
        if (code == x.code.data()) v = &x;
      if (!v || !std::isfinite(v->value) || std::fabs(v->value) >= 1e10) {
        std::fprintf(f_, "%16s", "");
        continue;
      }
      std::fprintf(f_, "%14.3f", v->value);
      if (v->lli)
        std::fprintf(f_, "%1d", v->lli % 10);
      else
        std::fprintf(f_, " ");
      if (v->ssi)
        std::fprintf(f_, "%1d", v->ssi % 10);
      else
        std::fprintf(f_, " ");
    }
    std::fprintf(f_, "\n");
  }
  return std::ferror(f_) == 0;
}

bool RinexObsWriter::close(std::string &err) {
  if (!f_) return true;
  std::FILE *f = f_;
  f_ = nullptr;
  return closed_ok(f, path_, err);
}

bool write_rinex_nav(const std::string &path, const std::vector<Ephemeris> &ephemerides,
                     const KlobucharParams &gps_iono, const KlobucharParams &bds_iono,
                     std::string &err) {
  std::FILE *f = std::fopen(path.c_str(), "w");
  if (!f) {
    err = path + ": cannot write";
    return false;
  }
  header_line(f, fmt("%9.2f%11s%-20s%-20s", 3.04, "", "N: GNSS NAV DATA", "M: MIXED"),
              "RINEX VERSION / TYPE");
  pgm_line(f);
  const auto iono = [&](const char *kind, const std::array<double, 4> &v) {
    header_line(f, fmt("%-4s %12.4E%12.4E%12.4E%12.4E", kind, v[0], v[1], v[2], v[3]),
                "IONOSPHERIC CORR");
  };
  if (gps_iono.valid) {
    iono("GPSA", gps_iono.alpha);
    iono("GPSB", gps_iono.beta);
  }
  if (bds_iono.valid) {
    iono("BDSA", bds_iono.alpha);
    iono("BDSB", bds_iono.beta);
  }
  // The count at the records' date: simulated scenarios may be of any year.
  header_line(f, fmt("%6d", ephemerides.empty() ? 18 : gps_minus_utc_s(ephemerides.front().toc)),
              "LEAP SECONDS");
  header_line(f, "", "END OF HEADER");
  for (const Ephemeris &e : ephemerides) {
    if (e.sat.sys != Sys::GPS && e.sat.sys != Sys::BDS) continue;
    const bool bds = e.sat.sys == Sys::BDS;
    // toc in the system's own scale: BDT runs 14 s behind GPST on the same calendar.
    const CivilTime c = civil_from_gps(e.toc + (bds ? kBdtMinusGpst_s : 0.0));
    std::fprintf(f, "%c%02d %04d %02d %02d %02d %02d %02d%s%s%s\n", sys_letter(e.sat.sys),
                 e.sat.prn, c.year, c.month, c.day, c.hour, c.minute,
                 static_cast<int>(std::lround(c.second)), d19(e.af0_s).c_str(),
                 d19(e.af1_sps).c_str(), d19(e.af2_sps2).c_str());
    const auto line = [&](double a, double b, double c2, double d) {
      std::fprintf(f, "    %s%s%s%s\n", d19(a).c_str(), d19(b).c_str(), d19(c2).c_str(),
                   d19(d).c_str());
    };
    line(e.iode, e.crs_m, e.delta_n_radps, e.m0_rad);
    line(e.cuc_rad, e.e, e.cus_rad, e.sqrt_a_sqrtm);
    line(e.toe_sow_s, e.cic_rad, e.omega0_rad, e.cis_rad);
    line(e.i0_rad, e.crc_m, e.omega_rad, e.omega_dot_radps);
    line(e.idot_radps, bds ? 0.0 : 1.0, e.week, 0.0);
    line(e.ura_m, e.health, e.tgd_s[0], bds ? e.tgd_s[1] : e.iodc);
    // Transmission time in seconds of the record's own week (negative: before it starts).
    double ttr = 0.9999e9;
    if (std::isfinite(e.ttr.tow_s)) {
      const GpsTime week_start = bds ? gps_from_bdt(e.week, 0.0) : GpsTime{e.week, 0.0};
      ttr = e.ttr - week_start;
    }
    std::fprintf(f, "    %s%s\n", d19(ttr).c_str(),
                 d19(bds ? static_cast<double>(e.iodc) : e.fit_interval_h).c_str());
  }
  return closed_ok(f, path, err);
}

bool write_rinex_met(const std::string &path, const std::vector<MetSample> &samples,
                     const Eigen::Vector3d &sensor_ecef_m, double sensor_height_m,
                     std::string &err) {
  std::FILE *f = std::fopen(path.c_str(), "w");
  if (!f) {
    err = path + ": cannot write";
    return false;
  }
  header_line(f, fmt("%9.2f%11s%-20s", 3.04, "", "METEOROLOGICAL DATA"), "RINEX VERSION / TYPE");
  pgm_line(f);
  header_line(f, "SIM", "MARKER NAME");
  header_line(f, fmt("%6d%4s%2s%4s%2s%4s%2s", 3, "", "PR", "", "TD", "", "HR"),
              "# / TYPES OF OBSERV");
  header_line(f, fmt("%-20s%-20s%6s%7.1f%4s%2s", "simulated", "apvt-sim", "", 0.1, "", "PR"),
              "SENSOR MOD/TYPE/ACC");
  header_line(f,
              fmt("%14.4f%14.4f%14.4f%14.4f %2s", sensor_ecef_m.x(), sensor_ecef_m.y(),
                  sensor_ecef_m.z(), sensor_height_m, "PR"),
              "SENSOR POS XYZ/H");
  header_line(f, "", "END OF HEADER");
  const auto value = [](double v, double scale, double offset) {
    return std::isfinite(v) ? v * scale + offset : -9999.9;
  };
  for (const MetSample &s : samples) {
    const GpsTime t{s.time.week, std::round(s.time.tow_s)};
    const CivilTime c = civil_from_gps(t);
    std::fprintf(f, " %04d %2d %2d %2d %2d %2d%7.1f%7.1f%7.1f\n", c.year, c.month, c.day, c.hour,
                 c.minute, static_cast<int>(std::lround(c.second)),
                 value(s.pressure_pa, 0.01, 0.0), value(s.temperature_k, 1.0, -273.15),
                 value(s.humidity_pct, 1.0, 0.0));
  }
  return closed_ok(f, path, err);
}

}  // namespace apvt
