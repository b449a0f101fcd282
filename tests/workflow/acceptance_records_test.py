#!/usr/bin/python3
"""bench/compare_engines.py: a run's record (--summarize) stands for its trajectory.

Two seeds of the tiny scene are run; their records must give the comparison the same statistics
as the trajectories themselves (JSON keeps every double), a record must refuse a window it was
not made with, and one seed given twice in a set must be refused (it would count one run as two
independent ones and shrink the error bar).

  /usr/bin/python3 acceptance_records_test.py FLOCSIM SOURCE_DIR WORK_DIR
"""
import importlib.util
import json
import os
import shutil
import subprocess
import sys


def main():
    flocsim, source, work = sys.argv[1:4]
    compare = os.path.join(source, "bench", "compare_engines.py")
    scene = os.path.join(source, "tests", "workflow", "tiny_scene.toml")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    runs = []
    for seed in (1, 2):
        path = os.path.join(work, f"tiny_s{seed}.h5")
        subprocess.run([flocsim, "run", scene, "-o", path, "--quiet", "--set", f"run.seed={seed}"],
                       check=True)
        runs.append(path)
    records = os.path.join(work, "records")
    subprocess.run(["/usr/bin/python3", compare, "--summarize", *runs, "--engine", "test-build",
                    "--window", "0.1:0.4", "--window", "0.2:0.4", "--out", records], check=True)
    record_files = [os.path.join(records, f"tiny_s{seed}.json") for seed in (1, 2)]
    failures = []
    with open(record_files[1]) as f:
        record = json.load(f)
    if record["seed"] != 2 or record["engine"] != "test-build" or abs(record["dt"] - 2e-4) > 1e-18:
        failures.append(f"record identifies the run wrongly: seed {record['seed']}, engine "
                        f"{record['engine']}, dt {record['dt']}")
    if sorted(record["windows"]) != ["0.1:0.4", "0.2:0.4"]:
        failures.append(f"record windows {sorted(record['windows'])}")
    if abs(record["strain_reached"] - 0.4) > 1e-9:
        failures.append(f"strain reached {record['strain_reached']}")

    # Every statistic of the record is the trajectory's, to the last bit.
    spec = importlib.util.spec_from_file_location("compare_engines", compare)
    engines = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(engines)
    direct = engines.run_statistics(runs[1], (0.2, 0.4))
    if direct != record["windows"]["0.2:0.4"]:
        failures.append(f"record {record['windows']['0.2:0.4']} against the trajectory's {direct}")

    def table(a, b, window):
        done = subprocess.run(["/usr/bin/python3", compare, "--a", *a, "--b", *b, "--window", window],
                              capture_output=True, text=True)
        return done.returncode, done.stdout + done.stderr

    # The same runs as trajectories and as records: equal statistics, so every z is +0.00 and the
    # printed means are the same on both sides.
    rc, out = table(runs, record_files, "0.2:0.4")
    rows = [line for line in out.splitlines() if line.startswith("| ") and not line.startswith("| quantity")]
    if rc != 0 or len(rows) < 6:
        failures.append(f"trajectories against their records: rc {rc}\n{out}")
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[1] != cells[2] or cells[3] != "+0.00":
            failures.append(f"a record differs from its trajectory: {line}")
    rc, out = table(record_files, runs, "0.3:0.4")
    if rc == 0 or "no statistics for strain 0.3:0.4" not in out:
        failures.append(f"a window the records lack was not refused (rc {rc}):\n{out}")
    rc, out = table([runs[0], record_files[0]], runs, "0.2:0.4")
    if rc == 0 or "seed 1 appears twice" not in out:
        failures.append(f"a seed given twice was not refused (rc {rc}):\n{out}")
    for failure in failures:
        print("FAIL:", failure)
    if not failures:
        print(f"records of {len(runs)} runs stand for their trajectories; a missing window and a "
              "repeated seed are refused")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
