#!/usr/bin/env python3
"""Which Fast DDS files in /dev/shm belong to one test's processes, and removing the stale ones.

Other runs may use /dev/shm at the same time, so a file counts as this test's only if it is
  - mapped or open by one of the test's processes while they ran (`snapshot`, taken mid-run;
    this is the only way to attribute the randomly named segments fastrtps_<16 hex>), or
  - a port of one of the test's domains: Fast DDS 2.9 names SHM ports after the RTPS port numbers,
    which for domain D lie in [7400 + 250·D, 7400 + 250·D + 250) (fastrtps_portN, its _el lock,
    sem.fastrtps_portN_mutex), or
  - a data-sharing pool of one of the test's processes: fast_datasharing_<GUID prefix>_<entity>,
    whose prefix bytes 4 and 5 are the writer's pid, little endian (01.0f.HH.HH.PP.PP.RR.RR...).

Usage:
  shm_files.py snapshot PID...                       names mapped or open by these processes
  shm_files.py leftovers --seen F --domains D... --pids P...
                                                     the test's files still present, one per line,
                                                     "<kind> <in-use|unused> <name>"
  shm_files.py clean-ports --domains D...            removes the test's lock-less port files that
                                                     no process has open or mapped (the launcher's
                                                     rule, docs/launch.md), prints what it removed
"""
import argparse
import os
import re
import sys
import time

SHM = "/dev/shm"
PREFIXES = ("fastrtps_", "fast_datasharing_", "sem.fastrtps_", "sem.fast_datasharing_")
PORT_RE = re.compile(r"^(?:sem\.)?fastrtps_port(\d+)(?:_el|_sl|_mutex)?$")
DATASHARING_RE = re.compile(r"^fast_datasharing_01\.0f\.[0-9a-f]{2}\.[0-9a-f]{2}\.([0-9a-f]{2})\.([0-9a-f]{2})\.")


def fastdds_files():
    try:
        return sorted(n for n in os.listdir(SHM) if n.startswith(PREFIXES))
    except FileNotFoundError:
        return []


def names_used_by(pids):
    """Names under /dev/shm that these processes have mapped or open."""
    used = set()
    for pid in pids:
        try:
            with open(f"/proc/{pid}/maps") as maps:
                for line in maps:
                    at = line.find(SHM + "/")
                    if at >= 0:
                        used.add(line[at + len(SHM) + 1:].strip().split(" ")[0])
        except OSError:
            pass
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    target = os.readlink(f"/proc/{pid}/fd/{fd}")
                except OSError:
                    continue
                if target.startswith(SHM + "/"):
                    used.add(target[len(SHM) + 1:].split(" ")[0])
        except OSError:
            pass
    return used


def all_pids():
    return [p for p in os.listdir("/proc") if p.isdigit()]


def port_domain(name):
    m = PORT_RE.match(name)
    if not m:
        return None
    port = int(m.group(1))
    return (port - 7400) // 250 if port >= 7400 else None


def classify(names, seen, domains, pids):
    """Yields (kind, name) for the names that are the test's."""
    pid16 = {int(p) & 0xFFFF for p in pids}
    for name in names:
        m = DATASHARING_RE.match(name)
        if port_domain(name) in domains:
            yield "port", name
        elif m and (int(m.group(1), 16) | int(m.group(2), 16) << 8) in pid16:
            yield "datasharing", name
        elif name in seen:
            yield ("port" if PORT_RE.match(name) else "segment"), name


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("command", choices=["snapshot", "leftovers", "clean-ports"])
    parser.add_argument("pid_args", nargs="*")
    parser.add_argument("--seen")
    parser.add_argument("--domains", nargs="*", type=int, default=[])
    parser.add_argument("--pids", nargs="*", default=[])
    a = parser.parse_args()

    if a.command == "snapshot":
        for name in sorted(names_used_by(a.pid_args)):
            if name.startswith(PREFIXES):
                print(name)
        return 0

    seen = set()
    if a.seen and os.path.exists(a.seen):
        seen = {line.strip() for line in open(a.seen) if line.strip()}
    domains = set(a.domains)
    if a.command == "leftovers":
        ours = list(classify(fastdds_files(), seen, domains, a.pids))
        in_use = names_used_by(all_pids()) if ours else set()
        for kind, name in ours:
            print(kind, "in-use" if name in in_use else "unused", name)
        return 0

    # clean-ports: the launcher's rule 4 (no live process has it open or mapped, checked twice
    # 50 ms apart), restricted to ports of this test's domains, which no other run uses.
    candidates = [n for n in fastdds_files() if port_domain(n) in domains]
    if not candidates:
        return 0
    first = names_used_by(all_pids())
    time.sleep(0.05)
    second = names_used_by(all_pids())
    for name in candidates:
        if name in first or name in second:
            continue
        try:
            os.unlink(os.path.join(SHM, name))
            print(name)
        except OSError:
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
