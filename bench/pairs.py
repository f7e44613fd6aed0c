#!/usr/bin/env python3
"""Times commands run in turn (interleaved), each run measured on its own process.

usage: pairs.py --runs N [--pin CPU] [--log DIR] NAME=COMMAND [NAME=COMMAND ...]

COMMAND is one shell-quoted string (split with shlex, run without a shell). After one
untimed warm-up run of each, N rounds run every command once, the order reversed every
other round, so that a machine whose speed drifts (this VM's does, by up to 2x in an hour)
slows both alike. Per run: wall time from spawn to exit (perf_counter), and the child's
own CPU time (user + system) from wait4's rusage, to the microsecond, with no wrapper
process inside the measurement. Peak RSS comes from the warm-up run under GNU time (%M):
a child spawned by Python inherits the interpreter's high-water mark in its rusage, one
forked by GNU time does not (0 without /usr/bin/time). Prints one line per command:
    NAME wall_median_s wall_mean_s wall_min_s wall_max_s cpu_median_s cpu_mean_s rss_kb
A command that exits non-zero stops everything with exit 1.
"""
import os
import shlex
import statistics
import sys
import time


def run_once(argv, log_path, pin):
    if pin is not None:
        argv = ["taskset", "-c", str(pin)] + argv
    with open(log_path, "wb") as log:
        t0 = time.perf_counter()
        pid = os.posix_spawnp(argv[0], argv, os.environ,
                              file_actions=[(os.POSIX_SPAWN_DUP2, log.fileno(), 1),
                                            (os.POSIX_SPAWN_DUP2, log.fileno(), 2)])
        _, status, ru = os.wait4(pid, 0)
        wall = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"pairs.py: {argv[0]} exited with {code} (see {log_path})")
    return wall, ru.ru_utime + ru.ru_stime


def peak_rss_kb(argv, log_path, pin):
    """One run under GNU time, for its %M (kB); 0 where GNU time is missing."""
    gnu_time = "/usr/bin/time"
    if not os.access(gnu_time, os.X_OK):
        run_once(argv, log_path, pin)
        return 0
    rss_path = log_path + ".rss"
    run_once([gnu_time, "-f", "%M", "-o", rss_path] + argv, log_path, pin)
    with open(rss_path) as f:
        lines = f.read().split()
    os.remove(rss_path)
    return int(lines[-1]) if lines else 0


def main():
    args = sys.argv[1:]
    runs, pin, log_dir, cmds = None, None, ".", []
    while args:
        a = args.pop(0)
        if a in ("--runs", "--pin", "--log") and args:
            v = args.pop(0)
            if a == "--runs":
                runs = int(v)
            elif a == "--pin":
                pin = int(v)
            else:
                log_dir = v
        elif "=" in a and not a.startswith("-"):
            name, cmd = a.split("=", 1)
            cmds.append((name, shlex.split(cmd)))
        else:
            sys.exit(f"pairs.py: unknown argument '{a}'\n" + __doc__)
    if not runs or runs < 1 or not cmds:
        sys.exit("pairs.py: want --runs N (N >= 1) and at least one NAME=COMMAND\n" + __doc__)
    logs = {n: os.path.join(log_dir, f"{n}.log") for n, _ in cmds}
    # Warm-up (page cache, dynamic loader, CPU frequency), measuring the peak RSS.
    rss = {n: peak_rss_kb(argv, logs[n], pin) for n, argv in cmds}
    res = {n: [] for n, _ in cmds}
    for r in range(runs):
        for n, argv in (cmds if r % 2 == 0 else cmds[::-1]):
            res[n].append(run_once(argv, logs[n], pin))
    for n, _ in cmds:
        wall = [x[0] for x in res[n]]
        cpu = [x[1] for x in res[n]]
        print(f"{n} {statistics.median(wall):.4f} {statistics.fmean(wall):.4f} {min(wall):.4f} "
              f"{max(wall):.4f} {statistics.median(cpu):.4f} {statistics.fmean(cpu):.4f} {rss[n]}")


if __name__ == "__main__":
    main()
