"""End to end with a real software receiver (ctest label "gnss-sdr", about 3 minutes):

1. gps-sdr-sim (built from ../shared/third_party at test time, into the build folder) makes
   120 s of GPS L1 C/A at the USNO antenna from the day's broadcast file (IODC patched:
   patch_iodc.py says why).
2. GNSS-SDR 0.0.17 runs on it in real time with its monitors on, to 127.0.0.1, on ports
   chosen per run, into apvt-gnss-sdr-bridge (ports from the receiver's own .conf), which
   keeps two satellites for the last 30 s (--scenario ... keep=highest2).
3. apvt-node solves on a private LCM bus beside a constant-pressure barometer stream at the
   generation height (apvt-baro-pub --csv); lcm-logger records everything.
4. Checks: the node's open-sky fixes lie within a stated bound of the generation position
   (GNSS-SDR's own fixes, from its PVT monitor, printed beside); the blocked 30 s are
   CLOCK_BARO fixes from two satellites; apvt-nmea serves the NMEA and gpsd reports the same
   fix (`gpspipe -w`, Debian gpsd-clients); the recorded log replays in
   process to the live answers.
The recording, trimmed to the node's input, is left in BUILD/gnss_sdr_e2e/ for
scripts/golden.sh's gnss_sdr case (its committed copy is tests/replay/golden/gnss_sdr.in.lcmlog).

Fails when gnss-sdr, gpsd or gcc is missing; skips (exit 77) only when ../shared is absent
and APVT_REQUIRE_SHARED is not set."""
import json
import math
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

import lcm

from apvt import (bridge_status_t, obs_epoch_t, pvt_t, receiver_pvt_t, scenario_t)

BIN = os.environ.get("APVT_BIN", "build/bin")
SHARED = os.environ.get("APVT_SHARED", "../shared")
WORK = os.environ.get("APVT_E2E_DIR", "build/gnss_sdr_e2e")
HERE = os.path.dirname(os.path.abspath(__file__))
VENV_BIN = os.path.dirname(sys.executable)

LAT, LON, HGT = 38.918962389, -77.066223595, 48.8784  # USNO antenna, gps-sdr-sim -l
START = "2005/01/20,12:00:00"
DURATION_S = 120
# The last 30 s blocked. The window must open after the bridge's first epoch, and the
# receiver's first fix comes 36-42 s into the signal: 8 s of margin.
SCENARIO = "open=40s,blocked=30s,start=12:00:50,keep=highest2"
# Stated bounds (README "GNSS-SDR as a live source"): every open-sky FULL fix within 3 m of the
# generation position, 3-D RMS within 1 m; blocked fixes within 10 m.
MAX_FULL_ERROR_M, MAX_FULL_RMS_M, MAX_BLOCKED_ERROR_M = 3.0, 1.0, 10.0
LEAP_2005_S = 13


REPORT = []


def log(msg):
    print("e2e: " + msg, flush=True)
    REPORT.append(msg)


def skip(msg):
    # CI has ../shared (APVT_REQUIRE_SHARED=1, .ci/run): there a missing file is a failure.
    if os.environ.get("APVT_REQUIRE_SHARED") == "1":
        raise AssertionError(msg + " (APVT_REQUIRE_SHARED is set)")
    print("e2e: SKIP: " + msg, flush=True)
    sys.exit(77)


def free_port(kind):
    s = socket.socket(socket.AF_INET, kind)
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def ecef(lat_deg, lon_deg, h):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - e2) + h) * math.sin(la))


TRUTH = ecef(LAT, LON, HGT)


def enu(x):
    d = [x[i] - TRUTH[i] for i in range(3)]
    la, lo = math.radians(LAT), math.radians(LON)
    e = -math.sin(lo) * d[0] + math.cos(lo) * d[1]
    n = -math.sin(la) * math.cos(lo) * d[0] - math.sin(la) * math.sin(lo) * d[1] + math.cos(la) * d[2]
    u = math.cos(la) * math.cos(lo) * d[0] + math.cos(la) * math.sin(lo) * d[1] + math.sin(la) * d[2]
    return e, n, u


def stats(errors):
    """mean and RMS per axis, 3-D RMS."""
    if not errors:
        return "none"
    out = []
    for i, k in enumerate("ENU"):
        v = [e[i] for e in errors]
        out.append("%s %+.2f/%.2f" % (k, sum(v) / len(v), math.sqrt(sum(x * x for x in v) / len(v))))
    rms3 = math.sqrt(sum(sum(c * c for c in e) for e in errors) / len(errors))
    return "%d fixes, mean/RMS %s m, 3-D RMS %.2f m" % (len(errors), ", ".join(out), rms3)


def rms3d(errors):
    return math.sqrt(sum(sum(c * c for c in e) for e in errors) / len(errors))


def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(p / 100.0 * (len(v) - 1))))]


class GpsdClient(threading.Thread):
    """gpsd's TPV reports as `gpspipe -w` prints them (Debian gpsd-clients)."""

    def __init__(self, port):
        super().__init__(daemon=True)
        self.port, self.tpv, self.lines, self.stop = port, [], 0, threading.Event()
        self.proc = None

    def run(self):
        # gpsd listens a moment after it starts: retry until gpspipe stays connected.
        while not self.stop.is_set():
            self.proc = subprocess.Popen(["gpspipe", "-w", "127.0.0.1:%d" % self.port],
                                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
            for line in self.proc.stdout:
                self.lines += 1
                try:
                    m = json.loads(line)
                except ValueError:
                    continue
                if m.get("class") == "TPV":
                    self.tpv.append(m)
            self.proc.wait()
            if not self.stop.is_set():
                time.sleep(0.2)

    def close(self):
        self.stop.set()
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(5)


def stop(p, name, sig=signal.SIGINT, timeout=10):
    if p.poll() is None:
        p.send_signal(sig)
    try:
        rc = p.wait(timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = p.wait()
        raise AssertionError("%s did not stop on %s" % (name, sig))
    return rc


def read_log(path):
    ev = []
    for e in lcm.EventLog(path, "r"):
        ev.append((e.timestamp, e.channel, e.data))
    return ev


def main():
    gps_sim_src = os.path.join(SHARED, "third_party", "gps-sdr-sim")
    nav = os.path.join(SHARED, "data", "usno-2005-020", "brdc0200.05n")
    if not os.path.isfile(os.path.join(gps_sim_src, "gpssim.c")) or not os.path.isfile(nav):
        skip("../shared (gps-sdr-sim source, USNO nav file) is not here")
    for tool in ("gnss-sdr", "gpsd", "gpspipe", "gcc"):
        if not shutil.which(tool):
            raise AssertionError("%s is not installed (scripts/setup.sh installs it)" % tool)
    os.makedirs(WORK, exist_ok=True)
    work = os.path.abspath(WORK)
    t_start = time.time()

    # 1. The signal.
    sim = os.path.join(work, "gps-sdr-sim")
    if not os.path.exists(sim):
        subprocess.run(["gcc", "-O3", "-D_FILE_OFFSET_BITS=64", "-o", sim,
                        os.path.join(gps_sim_src, "gpssim.c"), "-lm"], check=True,
                       stderr=subprocess.DEVNULL)
    nav_iodc = os.path.join(work, "nav_iodc.n")
    subprocess.run([sys.executable, os.path.join(HERE, "gnss_sdr", "patch_iodc.py"), nav, nav_iodc],
                   check=True)
    sig = os.path.join(work, "sig.bin")
    t0 = time.time()
    subprocess.run([sim, "-e", nav_iodc, "-l", "%.9f,%.9f,%.4f" % (LAT, LON, HGT), "-t", START,
                    "-b", "8", "-s", "2600000", "-d", str(DURATION_S), "-o", sig], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log("gps-sdr-sim: %d s of signal in %.1f s (%d MB)" % (DURATION_S, time.time() - t0,
                                                        os.path.getsize(sig) >> 20))

    # 2. The receiver's configuration, ports chosen for this run.
    ports = {k: free_port(socket.SOCK_DGRAM) for k in ("MON", "PVT", "EPH", "NAV")}
    rx_dir = os.path.join(work, "rx")
    shutil.rmtree(rx_dir, ignore_errors=True)
    os.makedirs(os.path.join(rx_dir, "glog"))
    conf = open(os.path.join(HERE, "gnss_sdr", "receiver.conf.in")).read()
    for k, v in list(ports.items()) + [("SIGNAL", sig), ("OUTDIR", rx_dir + "/")]:
        conf = conf.replace("@%s_PORT@" % k if k in ports else "@%s@" % k, str(v))
    receiver_conf = os.path.join(work, "receiver.conf")
    open(receiver_conf, "w").write(conf)
    node_ini = os.path.join(work, "node.ini")
    # gps-sdr-sim puts no troposphere into the signal: the node must not take one out.
    open(node_ini, "w").write("PVT.systems=G\nPVT.tropo_model=none\n")
    # A static receiver at constant pressure: the standard atmosphere at the antenna's height.
    baro_csv = os.path.join(work, "baro.csv")
    p_pa = 101325.0 * (1 - 2.25577e-5 * HGT) ** 5.25588
    with open(baro_csv, "w") as f:
        f.write("time,pressure_pa,temperature_k\n")
        for s in range(DURATION_S + 5):
            f.write("2005-01-20T12:%02d:%02d,%.1f,%.2f\n" % (s // 60, s % 60, p_pa, 288.15 - 0.0065 * HGT))

    rnd = random.SystemRandom()
    url = "udpm://239.255.%d.%d:%d?ttl=0" % (rnd.randint(100, 250), rnd.randint(1, 254),
                                            rnd.randint(20000, 60000))
    rec = os.path.join(work, "recorded.lcmlog")
    for f in (rec,):
        if os.path.exists(f):
            os.remove(f)
    nmea_port, gpsd_port = free_port(socket.SOCK_STREAM), free_port(socket.SOCK_STREAM)
    timing_csv = os.path.join(work, "timing.csv")
    logs = {n: open(os.path.join(work, n + ".log"), "w")
            for n in ("logger", "node", "bridge", "nmea", "gpsd", "baro", "receiver")}
    procs = {}
    try:
        procs["logger"] = subprocess.Popen([os.path.join(VENV_BIN, "lcm-logger"), "--lcm-url=" + url,
                                            "-q", rec], stdout=logs["logger"], stderr=logs["logger"])
        procs["node"] = subprocess.Popen([os.path.join(BIN, "apvt-node"), "--config", node_ini,
                                          "--lcm-url", url], stderr=logs["node"])
        procs["nmea"] = subprocess.Popen([os.path.join(BIN, "apvt-nmea"), "--config", node_ini,
                                          "--lcm-url", url, "--tcp-port", str(nmea_port),
                                          "--file", os.path.join(work, "node.nmea")],
                                         stderr=logs["nmea"])
        procs["bridge"] = subprocess.Popen(
            [os.path.join(BIN, "apvt-gnss-sdr-bridge"), "--gnss-sdr-config", receiver_conf,
             "--config", node_ini, "--lcm-url", url, "--bind", "127.0.0.1",
             "--scenario", SCENARIO, "--week-from", "2000-01-01", "--timing-csv", timing_csv],
            stderr=logs["bridge"])
        time.sleep(0.5)
        gpsd_sock = os.path.join(work, "gpsd.sock")
        procs["gpsd"] = subprocess.Popen(["gpsd", "-N", "-n", "-S", str(gpsd_port), "-F", gpsd_sock,
                                          "tcp://127.0.0.1:%d" % nmea_port],
                                         stdout=logs["gpsd"], stderr=logs["gpsd"])
        gpsd_client = GpsdClient(gpsd_port)
        gpsd_client.start()
        for name in ("node", "bridge", "nmea", "gpsd", "logger"):
            assert procs[name].poll() is None, "%s exited at start (see %s/%s.log)" % (name, work, name)

        # 3. The receiver in real time, and the barometer paced on the signal's clock: sample
        # time 12:00:00 + t goes out when the receiver is at signal time t.
        launch = time.time()
        procs["baro"] = subprocess.Popen(
            [os.path.join(BIN, "apvt-baro-pub"), "--csv", baro_csv, "--lcm-url", url, "--speed", "1",
             "--start-at", "%.3f" % launch, "--origin", "12:00:00", "--quiet"], stderr=logs["baro"])
        rx = subprocess.run(["gnss-sdr", "--config_file=" + receiver_conf,
                             "--log_dir=" + os.path.join(rx_dir, "glog")], cwd=rx_dir,
                            stdin=subprocess.DEVNULL, stdout=logs["receiver"],
                            stderr=subprocess.STDOUT, timeout=DURATION_S + 60)
        log("gnss-sdr 0.0.17: exit %d after %.1f s" % (rx.returncode, time.time() - launch))
        assert rx.returncode == 0, "gnss-sdr failed (see %s/receiver.log)" % work
        time.sleep(1.0)
        for name in ("baro", "bridge"):
            assert stop(procs[name], name) == 0, "%s exit code (see %s/%s.log)" % (name, work, name)
        time.sleep(1.0)  # the node answers the last epoch, gpsd reports it
        gpsd_client.close()
        for name in ("node", "nmea"):
            assert stop(procs[name], name) == 0, "%s exit code" % name
        stop(procs["gpsd"], "gpsd", signal.SIGTERM)
        time.sleep(0.3)
        stop(procs["logger"], "lcm-logger")
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        for f in logs.values():
            f.close()
        if os.environ.get("APVT_E2E_KEEP_SIGNAL") != "1" and os.path.exists(sig):
            os.remove(sig)
        shutil.rmtree(os.path.join(rx_dir, "glog"), ignore_errors=True)

    # 4. What the bus carried.
    events = read_log(rec)
    by = {}
    for t, ch, d in events:
        by.setdefault(ch, []).append((t, d))
    log("recorded %d events: %s" % (len(events), ", ".join(
        "%s %d" % (ch, len(v)) for ch, v in sorted(by.items()))))
    obs = [obs_epoch_t.decode(d) for _, d in by.get("APVT_OBS", [])]
    pvts = [(t, pvt_t.decode(d)) for t, d in by.get("APVT_PVT", [])]
    rpvt = [receiver_pvt_t.decode(d) for _, d in by.get("APVT_RECEIVER_PVT", [])]
    phase = {round(s.gps_tow_s, 3): s for s in (scenario_t.decode(d) for _, d in by.get("APVT_SCENARIO", []))}
    bstat = [bridge_status_t.decode(d) for _, d in by.get("APVT_BRIDGE_STATUS", [])]
    assert obs, "no observation epoch reached the bus"
    assert len(pvts) == len(obs), "%d solutions for %d epochs" % (len(pvts), len(obs))
    assert all(o.gps_week == 1306 for o in obs), "week not resolved to 1306"
    last = bstat[-1]
    assert last.stopping
    log("bridge: %d epochs, %d ephemerides, %d Klobuchar, %d receiver fixes, first fix %d/%.2f; "
        "dropped: %s" % (last.epochs, last.ephemerides, last.ionos, last.receiver_fixes,
                         last.first_fix_week, last.first_fix_tow_s,
                         "; ".join("%s %d" % (r, c) for r, c in zip(last.drop_reason, last.drop_count))))
    assert last.ephemerides >= 8 and last.ionos >= 1

    open_err, blocked_err, modes = [], [], {}
    first_tow, last_tow = obs[0].gps_tow_s, obs[-1].gps_tow_s
    for _, p in pvts:
        ph = phase.get(round(p.gps_tow_s, 3))
        ph = ph.phase if ph else 0
        modes.setdefault(ph, {}).setdefault(p.mode, 0)
        modes[ph][p.mode] += 1
        if p.mode == 0:
            continue
        e = enu(p.ecef_m)
        if ph == 2:
            blocked_err.append(e)
        elif ph == 1 and p.mode == 1:  # the open phase; FULL valid or not (alert limits)
            open_err.append(e)
    rx_err = [enu(r.ecef_m) for r in rpvt if first_tow <= r.gps_tow_s <= last_tow - 30]
    rx_all = [enu(r.ecef_m) for r in rpvt]
    n_epochs = len(pvts)
    fixes = sum(1 for _, p in pvts if p.mode > 0)
    log("epochs %.0f..%.0f (GPST tow): %d, fixes %d (availability %.1f %%); modes by phase "
        "(0 outside, 1 open, 2 blocked: {mode: epochs}, 1 FULL 4 CLOCK_BARO): %s"
        % (first_tow, last_tow, n_epochs, fixes, 100.0 * fixes / n_epochs, modes))
    log("apvt    open sky: %s" % stats(open_err))
    log("GNSS-SDR same span: %s" % stats(rx_err))
    log("GNSS-SDR whole run: %s" % stats(rx_all))
    log("apvt    blocked (2 satellites): %s" % stats(blocked_err))
    assert open_err, "no FULL fix"
    worst = max(math.sqrt(sum(c * c for c in e)) for e in open_err)
    assert worst <= MAX_FULL_ERROR_M, "a FULL fix is %.2f m off (bound %.1f)" % (worst, MAX_FULL_ERROR_M)
    assert rms3d(open_err) <= MAX_FULL_RMS_M, "FULL 3-D RMS %.2f m" % rms3d(open_err)
    blocked = [p for _, p in pvts if phase.get(round(p.gps_tow_s, 3)) and
               phase[round(p.gps_tow_s, 3)].phase == 2]
    cb = [p for p in blocked if p.mode == 4]
    assert len(blocked) >= 28, "%d blocked epochs" % len(blocked)
    n_obs = {round(o.gps_tow_s, 3): o.n_obs for o in obs}
    blocked_n = [n_obs.get(round(p.gps_tow_s, 3), 0) for p in blocked]
    assert all(n <= 2 for n in blocked_n), "a blocked epoch has more than 2 satellites"
    # A satellite the receiver delivers after its epoch was published is dropped by the bridge
    # and counted ("late for its epoch"); on a loaded machine (the suite runs in parallel) one
    # of the two kept ones may be. Such an epoch has no aided fix to give: it must be NONE,
    # and every epoch that has its two satellites must be a CLOCK_BARO fix.
    late = dict(zip(last.drop_reason, last.drop_count)).get("late for its epoch", 0)
    short = sum(1 for n in blocked_n if n < 2)
    log("blocked epochs short of 2 satellites: %d of %d (bridge: %d late observations)"
        % (short, len(blocked), late))
    assert short == 0 or late > 0, "blocked epochs short of 2 satellites with nothing late"
    assert short <= len(blocked) // 5, "%d of %d blocked epochs short" % (short, len(blocked))
    log("CLOCK_BARO in the blockage: %d of %d epochs (%d valid), kept %s" % (
        len(cb), len(blocked), sum(1 for p in cb if p.valid),
        ",".join("G%02d" % s.prn for s in phase[round(blocked[0].gps_tow_s, 3)].kept)))
    for p, n in zip(blocked, blocked_n):
        assert (p.mode == 4) == (n == 2), "blocked epoch %.1f: %d satellites, mode %d" % (
            p.gps_tow_s, n, p.mode)
    worst_b = max(math.sqrt(sum(c * c for c in e)) for e in blocked_err)
    assert worst_b <= MAX_BLOCKED_ERROR_M, "a blocked fix is %.2f m off" % worst_b

    # Latency: last datagram of an epoch (bridge's clock) to its APVT_PVT at lcm-logger.
    last_dgram = {}
    for line in open(timing_csv).read().splitlines()[1:]:
        tow, t_last, _ = line.split(",")
        last_dgram[round(float(tow), 3)] = int(t_last)
    lat = [(t - last_dgram[round(p.gps_tow_s, 3)]) * 1e-3 for t, p in pvts
           if round(p.gps_tow_s, 3) in last_dgram]
    log("latency, last datagram of an epoch to its APVT_PVT: p50 %.2f ms, p99 %.2f ms, max %.2f ms"
        " (%d epochs)" % (pct(lat, 50), pct(lat, 99), max(lat), len(lat)))
    assert pct(lat, 99) < 500, "p99 latency %.1f ms" % pct(lat, 99)

    # gpsd's view of the node's fixes: TPV time is UTC (gpsd puts the 2005 date in 2024: its
    # own rollover guess), matched by time of day.
    by_tod = {round((p.gps_tow_s - LEAP_2005_S) % 86400, 2): p for _, p in pvts}
    # gpsd may report an epoch more than once (one TPV per sentence that completes it).
    matched, worst_deg, worst_h, seen = 0, 0.0, 0.0, set()
    for t in gpsd_client.tpv:
        if "time" not in t or t.get("mode", 0) < 2:
            continue
        hh, mm, ss = t["time"][11:-1].split(":")
        tod = round((int(hh) * 3600 + int(mm) * 60 + float(ss)) % 86400, 2)
        p = by_tod.get(tod)
        if p is None or p.mode == 0:
            continue
        matched += tod not in seen
        seen.add(tod)
        worst_deg = max(worst_deg, abs(t["lat"] - p.lat_deg), abs(t["lon"] - p.lon_deg))
        if "altHAE" in t:
            worst_h = max(worst_h, abs(t["altHAE"] - p.height_m))
    tail = [t for t in gpsd_client.tpv if "lat" in t][-1:] or [{}]
    log("gpsd (gpspipe -w): %d JSON lines, %d TPV, %d epochs matched to the node's fixes, largest difference "
        "%.1e deg, %.4f m in height; last TPV %s" % (
            gpsd_client.lines, len(gpsd_client.tpv), matched, worst_deg, worst_h,
            json.dumps({k: tail[0].get(k) for k in ("mode", "status", "time", "lat", "lon", "altHAE",
                                                    "eph", "epv", "sep")})))
    assert matched >= 20, "gpsd reported %d of the node's fixes" % matched
    assert worst_deg < 1e-7 and worst_h < 0.002, "gpsd's fix differs from the node's"

    # Trimmed to the node's input, the recording is the golden input of the gnss_sdr replay
    # case, and it replays to the live answers. lcm-logger stamps events from its receive
    # thread, a few microseconds out of order now and then (a replay refuses time going back):
    # the stamps are made non-decreasing, in the logger's order.
    keep = {"APVT_EPHEMERIS", "APVT_IONO", "APVT_OBS", "APVT_BARO", "APVT_SCENARIO",
            "APVT_RECEIVER_PVT"}
    first_obs_us = by["APVT_OBS"][0][0]
    golden_in = os.path.join(work, "gnss_sdr.in.lcmlog")
    trimmed = lcm.EventLog(golden_in, "w", overwrite=True)
    n, last_t, moved = 0, 0, 0
    for t, ch, data in events:
        # The barometer before the receiver's first epoch is of no use to anyone.
        if ch in keep and (ch != "APVT_BARO" or t >= first_obs_us - 5000000):
            if t < last_t:
                moved += 1
            last_t = max(t, last_t)
            trimmed.write_event(last_t, ch, data)
            n += 1
    trimmed.close()
    log("golden input: %d events in %s (%d stamps moved forward, by microseconds)" % (
        n, golden_in, moved))
    out_log = os.path.join(work, "replayed.lcmlog")
    r = subprocess.run([os.path.join(BIN, "apvt-replay"), "--log", golden_in, "--config", node_ini,
                        "--out", out_log, "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, "replay of the recording: exit %d\n%s" % (r.returncode, r.stderr)
    d = subprocess.run([os.path.join(BIN, "apvt-log-diff"), rec, out_log], capture_output=True,
                       text=True)
    log("replayed recording against the live answers: %s" % d.stdout.strip().splitlines()[-1])
    assert d.returncode == 0, d.stdout
    log("ok in %.0f s" % (time.time() - t_start))
    open(os.path.join(work, "report.txt"), "w").write("\n".join(REPORT) + "\n")


if __name__ == "__main__":
    main()
