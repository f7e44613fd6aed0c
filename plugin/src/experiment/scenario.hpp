// The paper's experiment as a reusable blockage model: open sky (every satellite above the
// mask) for a while, then a street canyon that leaves only two satellites, repeated through
// a day. Used by apvt-solve --scenario and, later, by the RINEX publisher, so that an
// offline run and a live run over the bus see exactly the same blockage.
#pragma once

#include <string>
#include <vector>

#include "gnss/ephemeris.hpp"
#include "gnss/types.hpp"
#include "solver/spp.hpp"

namespace apvt {

enum class KeepPolicy : uint8_t {
  Highest2,  ///< the pair that stays above the mask throughout with the highest minimum
             ///< elevation: what a street canyon leaves
  Best2,     ///< the pair with the lowest mean aided PDOP: an optimistic bound
  List,      ///< the named satellites that are tracked ("C06,C09", or three or more)
};

struct ScenarioSpec {
  double open_s = 1800;
  double blocked_s = 3600;
  double start_sod_s = 0;  ///< time of day (GPST) the first open phase starts
  double every_s = 0;      ///< repeat period; 0 = one window
  KeepPolicy keep = KeepPolicy::Highest2;
  std::vector<SatId> keep_list;
};

/// Parses "open=30m,blocked=60m,start=HH:MM:SS,keep=highest2|best2|C06,C09" (durations in
/// s, m or h). Returns false with a message naming the bad item.
bool parse_scenario(const std::string &text, ScenarioSpec &spec, std::string &err);
/// "2h", "30m", "45s", "90" (seconds).
bool parse_duration_s(const std::string &text, double &seconds);
/// The --scenario and --scenario-every options together (every may be empty: one window),
/// as apvt-solve and apvt-rinex-pub take them; err names the option that was wrong.
bool parse_scenario_options(const std::string &scenario, const std::string &every,
                            ScenarioSpec &spec, std::string &err);

enum class Phase : uint8_t { Outside, Open, Blocked };
const char *phase_name(Phase p);

struct ScenarioWindow {
  int index = 0;
  GpsTime open_start, block_start, block_end;
  std::vector<SatId> kept;  ///< empty until chosen
  bool chosen = false;
  GpsTime chosen_at;  ///< the blocked epoch the kept satellites were chosen at
  double min_elevation_deg = kNaN;  ///< of the kept pair over the blocked phase
  double mean_aided_pdop = kNaN;    ///< CLOCK_BARO geometry of the kept pair
};

/// Plans windows over [first, last] and filters epochs. Satellite choice needs the receiver
/// position (the last fix), the ephemerides and the satellites tracked at block start.
class Scenario {
 public:
  Scenario(const ScenarioSpec &spec, const GpsTime &first_epoch, const GpsTime &last_epoch);
  const std::vector<ScenarioWindow> &windows() const { return windows_; }

  /// Phase of t and the window it belongs to (-1 outside).
  Phase phase_at(const GpsTime &t, int &window) const;

  /// Applies the blockage to an epoch: during a blocked phase only the kept satellites
  /// remain. The pair is chosen at the first blocked epoch that tracks two survivors
  /// (satellites with the selected code that stay above the mask, looked ahead with the
  /// ephemerides over the whole blocked phase); blocked epochs before it keep nothing. A
  /// live stream's epoch can arrive short of channels, and one such epoch must not empty the
  /// whole window. Returns the phase; `window` is set as in phase_at.
  Phase apply(ObsEpoch &epoch, int &window, const NavContext &nav, const SppConfig &cfg,
              const Eigen::Vector3d &position_m);

 private:
  void choose(ScenarioWindow &w, const ObsEpoch &epoch, const NavContext &nav, const SppConfig &cfg,
              const Eigen::Vector3d &position_m);
  ScenarioSpec spec_;
  std::vector<ScenarioWindow> windows_;
};

}  // namespace apvt
