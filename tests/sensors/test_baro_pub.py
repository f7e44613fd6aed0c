"""apvt-baro-pub as a process: a fake Linux IIO sysfs tree (--iio-root), a CSV log, the
time-of-day transplant, option errors and a clean SIGTERM, on a private udpm bus."""
import os
import signal
import subprocess
import sys
import tempfile
import time

from apvt import baro_t

import bus_proc
from bus_proc import BIN, wait_for

EXE = os.path.join(BIN, "apvt-baro-pub")


def gps_now_s():
    return time.time() - 315964800.0 + 18.0


def main():
    url = bus_proc.private_url()
    tmp = tempfile.mkdtemp(prefix="apvt_baro_")
    dev = os.path.join(tmp, "iio", "iio:device3")
    os.makedirs(dev)
    for name, text in (("name", "bmp280\n"), ("in_pressure_input", "100.500\n"),
                       ("in_temp_input", "22000\n")):
        with open(os.path.join(dev, name), "w") as f:
            f.write(text)
    listener = bus_proc.Listener(url, {"APVT_BARO": baro_t})
    try:
        # Live sensor at 20 Hz, 5 samples.
        r = subprocess.run([EXE, "--iio", "--iio-root", os.path.join(tmp, "iio"), "--rate-hz", "20",
                            "--count", "5", "--lcm-url", url], capture_output=True, text=True,
                           timeout=10)
        assert r.returncode == 0, r.stderr
        wait_for(lambda: len(listener.messages("APVT_BARO")) == 5, 3, "5 IIO samples")
        got = listener.messages("APVT_BARO")
        assert [m.sequence for m in got] == list(range(5))
        for m in got:
            assert abs(m.pressure_pa - 100500.0) < 1e-6 and abs(m.temperature_k - 295.15) < 1e-9
            assert m.sensor_id == "iio:device3 bmp280", m.sensor_id
            t = m.gps_week * 604800.0 + m.gps_tow_s
            assert abs(t - gps_now_s()) < 5, "time tag %.1f s off" % (t - gps_now_s())
        # Paced at 20 Hz on a fixed schedule: a late wake-up (a loaded machine) is followed by
        # a prompt one, so single intervals vary; the span of the four is the rate's.
        dt = [(b.gps_tow_s - a.gps_tow_s) for a, b in zip(got, got[1:])]
        assert all(d > 0 for d in dt), dt
        assert 0.15 < sum(dt) < 0.5, dt

        # A CSV log, as fast as possible, transplanted onto another day.
        csv = os.path.join(tmp, "log.csv")
        with open(csv, "w") as f:
            f.write("time,pressure_pa,temperature_k\n2023-09-11T00:00:00,100500,290.5\n"
                    "2023-09-11T13:00:00,100400,\nnot,a,row\n2023-09-11T23:55:00,100300,291\n")
        r = subprocess.run([EXE, "--csv", csv, "--time-of-day", "--day", "2020-06-25", "--speed", "0",
                            "--lcm-url", url], capture_output=True, text=True, timeout=10)
        assert r.returncode == 0, r.stderr
        assert "log.csv:4:" in r.stderr and "transplanted" in r.stderr, r.stderr
        wait_for(lambda: len(listener.messages("APVT_BARO")) == 8, 3, "3 CSV samples")
        csv_msgs = listener.messages("APVT_BARO")[5:]
        # 2020-06-25 is a Thursday: day 4 of GPS week 2111.
        assert [(m.gps_week, m.gps_tow_s) for m in csv_msgs] == [
            (2111, 4 * 86400.0), (2111, 4 * 86400.0 + 13 * 3600.0), (2111, 4 * 86400.0 + 86100.0)]
        assert csv_msgs[1].temperature_k != csv_msgs[1].temperature_k  # NaN: not measured
        assert "transplanted" in csv_msgs[0].sensor_id

        # Option errors are clear and exit 2.
        r = subprocess.run([EXE, "--csv", csv, "--rate-hz", "5"], capture_output=True, text=True)
        assert r.returncode == 2 and "--rate-hz is the sampling rate of --iio" in r.stderr, r.stderr
        r = subprocess.run([EXE, "--csv", csv, "--time-of-day"], capture_output=True, text=True)
        assert r.returncode == 2 and "--day" in r.stderr, r.stderr

        # A live publisher stops cleanly on SIGTERM.
        p = subprocess.Popen([EXE, "--iio", "--iio-root", os.path.join(tmp, "iio"), "--rate-hz", "10",
                              "--lcm-url", url, "--quiet"])
        time.sleep(0.5)
        p.send_signal(signal.SIGTERM)
        assert p.wait(3) == 0
        print("test_baro_pub: IIO, CSV, transplant, errors, SIGTERM ok on %s" % url)
    finally:
        listener.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
