"""./mint bench view: what the browser view costs a run.

Runs view/tests/shuttle.tcl (virtual time, paced at 1x so a page sees it as
a person would) three ways: without a view, with a view and no page, and
with the page open in headless chromium. Measures the CPU of the view's
server threads (named "mint-view") and of the whole ns process, in % of one
core over the paced wall time, and the page's update rate (server-sent
"log" events per second).

  view_cost.py BIN_DIR [--seconds S] [--fraction F] [--json FILE]"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import cdp  # noqa: E402

SCRIPT = os.path.join(HERE, "..", "tests", "shuttle.tcl")
TICK_S = os.sysconf("SC_CLK_TCK")


def cpu_by_thread(pid):
    """{tid: (name, cpu seconds)} of a live process."""
    out = {}
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except FileNotFoundError:
        return out
    for tid in tids:
        try:
            text = open(f"/proc/{pid}/task/{tid}/stat").read()
        except (FileNotFoundError, ProcessLookupError):
            continue
        name = text[text.index("(") + 1:text.rindex(")")]
        fields = text[text.rindex(")") + 2:].split()
        out[tid] = (name, (int(fields[11]) + int(fields[12])) / TICK_S)
    return out


def run(bin_dir, seconds, view, page, fraction):
    work = tempfile.mkdtemp(prefix="mint-bench-view-")
    env = dict(os.environ, MINT_OUT_DIR=work, MINT_SCRIPT_DIR=os.path.dirname(SCRIPT), SHUTTLE_STOP_S=str(seconds))
    if view:
        env.update(MINT_VIEW="127.0.0.1:0", MINT_VIEW_PACE="pause" if page else "realtime")
    browser = cdp.Browser() if page else None
    log = open(os.path.join(work, "ns.log"), "w")
    ns = subprocess.Popen([os.path.join(bin_dir, "ns"), SCRIPT], cwd=work, env=env, stdout=log, stderr=log)
    try:
        if page:
            url_file = os.path.join(work, "view.url")
            while not (os.path.exists(url_file) and open(url_file).read().strip()):
                if ns.poll() is not None:
                    raise RuntimeError("ns ended before its view started: " + open(os.path.join(work, "ns.log")).read())
                time.sleep(0.1)
            url = open(url_file).read().strip()
            browser.open(url + (f"?fraction={fraction}" if fraction != 1.0 else ""))
            browser.wait_for("document.body.dataset.ready === '1'")
            browser.eval("document.querySelector(\"#pace-box button[data-pace='realtime']\").click(), true")
        t0 = time.monotonic()
        seen = {}
        while ns.poll() is None:
            seen.update(cpu_by_thread(ns.pid))
            time.sleep(0.2)
        wall = time.monotonic() - t0
        if ns.returncode != 0:
            raise RuntimeError(f"ns exited {ns.returncode}: " + open(os.path.join(work, "ns.log")).read()[-2000:])
        updates = browser.eval("window.mintUpdates || 0") if page else 0
    finally:
        if browser:
            browser.close()
        if ns.poll() is None:
            ns.kill()
    shutil.rmtree(work, ignore_errors=True)
    view_cpu = sum(cpu for name, cpu in seen.values() if name == "mint-view")
    total_cpu = sum(cpu for _, cpu in seen.values())
    return {"wall_s": round(wall, 2), "view_threads_cpu_s": round(view_cpu, 3),
            "view_cpu_pct_of_core": round(100 * view_cpu / wall, 2), "ns_cpu_s": round(total_cpu, 2),
            "page_updates_per_s": round(updates / wall, 2) if page else None}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bin_dir")
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated (= wall, at 1x) seconds per run")
    ap.add_argument("--fraction", type=float, default=1.0, help="page update rate as a fraction of the tracking rate")
    ap.add_argument("--json")
    args = ap.parse_args()
    args.bin_dir = os.path.abspath(args.bin_dir)
    rows = {
        "no view (as fast as it goes)": run(args.bin_dir, args.seconds, False, False, args.fraction),
        "view, no page (1x)": run(args.bin_dir, args.seconds, True, False, args.fraction),
        "view, page open (1x)": run(args.bin_dir, args.seconds, True, True, args.fraction),
    }
    print(f"{'case':32} {'wall s':>7} {'view threads cpu s':>19} {'% of a core':>12} {'ns cpu s':>9} {'page updates/s':>15}")
    for name, r in rows.items():
        upd = "" if r["page_updates_per_s"] is None else f"{r['page_updates_per_s']:.1f}"
        print(f"{name:32} {r['wall_s']:7.1f} {r['view_threads_cpu_s']:19.3f} {r['view_cpu_pct_of_core']:12.2f} "
              f"{r['ns_cpu_s']:9.2f} {upd:>15}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"seconds": args.seconds, "fraction": args.fraction, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
