#!/usr/bin/env bash
# Installs what is missing (Debian packages, a project-local virtualenv with lcm==1.5.3),
# then configures and builds into build/. Idempotent and quick when everything is there.
# Sourced by run.sh and test.sh; can be run alone.
set -euo pipefail

APVT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
APVT_BUILD="${APVT_BUILD:-$APVT_ROOT/build}"
APVT_VENV="${APVT_VENV:-$APVT_ROOT/.venv}"
LCM_VERSION="1.5.3"
MATPLOTLIB_VERSION="3.11.2"  # PNG figures (scripts/apvt_plot.py)

# The bus: libglib2.0-dev and pkg-config for LCM's static library, a JDK to build the types
# jar, a desktop JRE for the lcm-spy window (build/bin/apvt-spy).
DEB_PACKAGES=(build-essential cmake ninja-build pkg-config python3-venv zlib1g-dev
  libeigen3-dev libgeographiclib-dev libcmocka-dev libglib2.0-dev rtklib
  default-jdk-headless default-jre)
# A real receiver for the end-to-end test and the bridge (tests/sensors/test_gnss_sdr_e2e.py):
# GNSS-SDR 0.0.17, protoc + libprotobuf for the bridge's monitor protos, gpsd as the NMEA
# consumer and gpsd-clients for its gpspipe (which the end-to-end test reads gpsd with). Without
# recommends: gpsd-clients still depends on GTK and matplotlib for its other clients.
DEB_PACKAGES_NO_RECOMMENDS=(gnss-sdr protobuf-compiler libprotobuf-dev gpsd gpsd-clients)

log() { printf '[setup] %s\n' "$*" >&2; }

missing_packages() {
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

install_debian_packages() {
  local missing=() bare=() sudo=()
  mapfile -t missing < <(missing_packages "${DEB_PACKAGES[@]}")
  mapfile -t bare < <(missing_packages "${DEB_PACKAGES_NO_RECOMMENDS[@]}")
  [ ${#missing[@]} -eq 0 ] && [ ${#bare[@]} -eq 0 ] && return 0
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  if [ ${#missing[@]} -gt 0 ]; then
    log "installing Debian packages: ${missing[*]}"
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
  if [ ${#bare[@]} -gt 0 ]; then
    log "installing Debian packages (no recommends): ${bare[*]}"
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends \
      "${bare[@]}" >/dev/null
  fi
}

install_venv() {
  if [ -x "$APVT_VENV/bin/python" ] &&
    "$APVT_VENV/bin/python" -c "import importlib.metadata as m,sys; sys.exit(m.version('lcm')!='$LCM_VERSION' or m.version('matplotlib')!='$MATPLOTLIB_VERSION')" 2>/dev/null; then
    return 0
  fi
  log "creating virtualenv $APVT_VENV with lcm==$LCM_VERSION"
  python3 -m venv "$APVT_VENV"
  "$APVT_VENV/bin/pip" install -q --disable-pip-version-check "lcm==$LCM_VERSION" \
    "matplotlib==$MATPLOTLIB_VERSION"
}

lcm_prefix() {
  "$APVT_VENV/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
}

# APVT_WERROR=1 (.ci/run) makes every compiler warning an error; APVT_SANITIZE=1
# (scripts/sanitize.sh) builds with AddressSanitizer + UBSan. A build folder configured with
# other values is configured again.
cmake_options() {
  local werror=OFF sanitize=OFF
  [ "${APVT_WERROR:-0}" = 1 ] && werror=ON
  [ "${APVT_SANITIZE:-0}" = 1 ] && sanitize=ON
  echo "-DAPVT_WERROR=$werror" "-DAPVT_SANITIZE=$sanitize"
}

configured_with() {
  local o
  for o in "$@"; do
    o="${o#-D}"
    grep -qx "${o%%=*}:BOOL=${o#*=}" "$APVT_BUILD/CMakeCache.txt" 2>/dev/null || return 1
  done
}

configure_and_build() {
  local prefix options
  prefix="$(lcm_prefix)"
  read -r -a options <<<"$(cmake_options)"
  if [ ! -f "$APVT_BUILD/build.ninja" ] || ! configured_with "${options[@]}"; then
    log "configuring $APVT_BUILD (${options[*]})"
    cmake -S "$APVT_ROOT" -B "$APVT_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_PREFIX_PATH="$prefix" "${options[@]}" >/dev/null
  fi
  log "building"
  cmake --build "$APVT_BUILD" -- -j"$(nproc)" | grep -Ev '^\[[0-9]+/[0-9]+\]' || true
  [ "${PIPESTATUS[0]}" -eq 0 ] || { log "build failed"; return 1; }
}

apvt_setup() {
  install_debian_packages
  install_venv
  configure_and_build
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  apvt_setup
fi
