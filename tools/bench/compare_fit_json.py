#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Paired comparison of two `fit_bench --json` runs on the same cases: per fit (case, condition)
# the difference of PA-MPJPE-12 (B - A), its mean with standard error and spread, how many fits
# moved, and the median CPU time and LM iterations of each run.
#   tools/bench/compare_fit_json.py a.json b.json
import json
import statistics
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: compare_fit_json.py A.json B.json")
    runs = []
    for path in sys.argv[1:]:
        try:
            with open(path) as f:
                runs.append({(r["case"], r["condition"]): r for r in json.load(f)["fits"]})
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"compare_fit_json.py: {path}: not a fit_bench --json file ({e})")
    a, b = runs
    if a.keys() != b.keys():
        sys.exit("compare_fit_json.py: the two runs have different cases or conditions")
    keys = sorted(a)
    d = [b[k]["pa_mpjpe_12_mm"] - a[k]["pa_mpjpe_12_mm"] for k in keys]
    sd = statistics.stdev(d) if len(d) > 1 else 0.0
    print(f"fits {len(d)}: PA-MPJPE-12 mean {statistics.mean(a[k]['pa_mpjpe_12_mm'] for k in keys):.1f} -> "
          f"{statistics.mean(b[k]['pa_mpjpe_12_mm'] for k in keys):.1f} mm; paired difference "
          f"{statistics.mean(d):+.1f} +- {sd / len(d) ** 0.5:.1f} (s.e.), sd {sd:.1f}; "
          f"unchanged (< 0.05 mm) {sum(abs(x) < 0.05 for x in d)}, moved > 10 mm {sum(abs(x) > 10 for x in d)}")
    for name, run in (("A", a), ("B", b)):
        print(f"{name}: CPU ms median {statistics.median(r['cpu_ms'] for r in run.values()):.1f}, "
              f"LM iterations median {statistics.median(r['iterations'] for r in run.values()):.0f}")


if __name__ == "__main__":
    main()
