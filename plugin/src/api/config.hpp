// The public configuration (apvt_config, its INI keys: see apvt.h and README) mapped onto the
// engine's typed EngineConfig. The one place where keys, text values and units meet.
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "apvt/apvt.h"
#include "solver/engine_config.hpp"

namespace apvt {

/// The engine's configuration from the public struct: degrees to radians, code lists split,
/// enumerations from their names. False with what is wrong (a string without its NUL, an
/// unknown name, a mode out of range, or a value validate() refuses).
bool engine_config_from(const apvt_config &in, EngineConfig &out, std::string &why);

/// The public struct for an engine configuration (apvt_config_default is this of the
/// defaults).
apvt_config api_config_from(const EngineConfig &in);

/// apvt_config_load() on a stream (the file's content, named `name` in messages): err gets
/// "name:line: problem" on failure.
apvt_status load_config_stream(apvt_config &config, std::istream &in, const std::string &name,
                               std::string &err);

/// Splits "C1C,C1, P1" into codes; empty items dropped.
std::vector<std::string> split_codes(const std::string &list);

}  // namespace apvt
