#!/usr/bin/env python3
"""./mint bench fuzz --seconds N [--runs R] [-j J] [--json F] [--only NAME,...]:
builds the fuzz harnesses (build/fuzz), runs each N seconds (or until R
executions, whichever comes first) over a copy of its seed corpus (J at a
time, default one after the other: the machine is shared) and prints executions,
executions per second, crashes and libFuzzer's coverage (its "cov:" figure).
A run stops at its first crash, leak or sanitizer report: crashes is then 1
and the report is saved under build/fuzz/findings/NAME/."""
import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
repo = os.path.abspath(os.path.join(here, "..", ".."))


def harnesses():
    text = open(os.path.join(here, "CMakeLists.txt")).read()
    m = re.search(r"set\(MINT_FUZZ_HARNESSES(.*?)\)", text, re.S)
    return m.group(1).split()


def run(name, exe, seconds, runs, findings):
    work = tempfile.mkdtemp(prefix="mint-fuzz-" + name + "-")
    try:
        corpus = os.path.join(work, "corpus")
        shutil.copytree(os.path.join(here, "corpus", name), corpus)
        os.makedirs(findings, exist_ok=True)
        env = dict(os.environ)
        # No allocation stacks while fuzzing (a third more executions on
        # allocation-heavy harnesses); a finding is replayed with them below.
        env.setdefault("ASAN_OPTIONS", "detect_leaks=1:malloc_context_size=0")
        env.setdefault("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
        p = subprocess.run([exe, "-seed=1", "-max_total_time=%d" % seconds, "-timeout=10", "-rss_limit_mb=2048",
                            "-print_final_stats=1"] + (["-runs=%d" % runs] if runs else []) + ["-artifact_prefix=" + findings + "/", corpus],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, cwd=work)
        log = p.stdout.decode(errors="replace")
        execs = re.findall(r"stat::number_of_executed_units:\s*(\d+)", log)
        rate = re.findall(r"stat::average_exec_per_sec:\s*(\d+)", log)
        cov = re.findall(r"\bcov: (\d+)", log)
        crashed = p.returncode != 0
        if crashed:
            with open(os.path.join(findings, "report.txt"), "w") as f:
                f.write(log)
                for artifact in re.findall(r"Test unit written to (\S+)", log):
                    replay_env = dict(env, ASAN_OPTIONS="detect_leaks=1:malloc_context_size=30")
                    replay = subprocess.run([exe, artifact], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                            env=replay_env, cwd=work)
                    f.write("\n--- replayed with allocation stacks: %s %s\n" % (exe, artifact))
                    f.write(replay.stdout.decode(errors="replace"))
        return {
            "execs": int(execs[-1]) if execs else None,
            "execs_per_s": int(rate[-1]) if rate else None,
            "crashes": 1 if crashed else 0,
            "coverage": int(cov[-1]) if cov else None,
        }
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(prog="./mint bench fuzz", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=int, default=30, help="per harness (default 30)")
    ap.add_argument("--runs", type=int, default=0, help="stop a harness after this many executions (default: none)")
    ap.add_argument("-j", dest="jobs", type=int, default=1, help="harnesses run at once (default 1)")
    ap.add_argument("--json", metavar="F", help="write the figures to F")
    ap.add_argument("--only", help="comma-separated harness names")
    ap.add_argument("--build", default=os.path.join(repo, "build", "fuzz"), help="fuzz build directory")
    a = ap.parse_args()
    if a.seconds < 1:
        ap.error("--seconds must be at least 1, not %d" % a.seconds)
    if a.runs < 0:
        ap.error("--runs must be 0 (no limit) or more, not %d" % a.runs)
    if a.jobs < 1:
        ap.error("-j must be at least 1, not %d" % a.jobs)
    names = harnesses()
    if a.only:
        wanted = a.only.split(",")
        unknown = [n for n in wanted if n not in names]
        if unknown:
            ap.error("unknown harness %s (have: %s)" % (", ".join(unknown), " ".join(names)))
        names = wanted
    subprocess.run([os.path.join(here, "build-fuzz.sh"), repo, a.build], check=True)
    results = {}
    print("%-18s %12s %10s %8s %9s" % ("harness", "execs", "execs/s", "crashes", "coverage"))
    def one(n):
        return n, run(n, os.path.join(a.build, "bin", n + "_fuzz"), a.seconds, a.runs,
                      os.path.join(a.build, "findings", n))

    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for n, r in pool.map(one, names):
            results[n] = r
            print("%-18s %12s %10s %8d %9s" % (n, r["execs"], r["execs_per_s"], r["crashes"], r["coverage"]),
                  flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"harnesses": results}, f, indent=2)
            f.write("\n")
    return 1 if any(r["crashes"] for r in results.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
