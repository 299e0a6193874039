"""./mint bench view: what the browser view costs a run.

Runs examples/diamond.tcl live (virtual time paced at 1x, as `./mint run
examples/diamond.tcl --view` does) and measures, over a window of the run
(--seconds of wall time from the first move on), the CPU of the view's
server threads (named "mint-view") and of the whole ns process, in % of one
core, and the page's update rate (server-sent "log" events per second):

  closed       the view serving, no page open
  open         the page open in headless chromium at the default rate
               (or --fraction of it)
  camera       the page open with the camera panel asking once a second
  reloaded     the page opened, then closed before the window: must cost
               what "closed" costs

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

EXAMPLES = os.path.normpath(os.path.join(HERE, "..", "..", "examples"))
SCRIPT = os.path.join(EXAMPLES, "diamond.tcl")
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


def totals(seen):
    return (sum(cpu for name, cpu in seen.values() if name == "mint-view"), sum(cpu for _, cpu in seen.values()))


def wait_for_url(ns, work):
    url_file = os.path.join(work, "view.url")
    while not (os.path.exists(url_file) and open(url_file).read().strip()):
        if ns.poll() is not None:
            raise RuntimeError("ns ended before its view started: " + open(os.path.join(work, "ns.log")).read())
        time.sleep(0.1)
    return open(url_file).read().strip()


def run(bin_dir, seconds, case, fraction):
    work = tempfile.mkdtemp(prefix="mint-bench-view-")
    page = case in ("open", "camera", "reloaded")
    env = dict(os.environ, MINT_OUT_DIR=work, MINT_SCRIPT_DIR=EXAMPLES, MINT_VIEW="127.0.0.1:0",
               MINT_VIEW_PACE="pause" if page else "realtime")
    browser = cdp.Browser() if page else None
    log = open(os.path.join(work, "ns.log"), "w")
    ns = subprocess.Popen([os.path.join(bin_dir, "ns"), SCRIPT], cwd=work, env=env, stdout=log, stderr=log)
    try:
        url = wait_for_url(ns, work)
        if page:
            browser.open(url + (f"?fraction={fraction}" if fraction != 1.0 else ""))
            browser.wait_for("document.body.dataset.ready === '1'")
            browser.eval("document.querySelector(\"#pace-box button[data-pace='realtime']\").click(), true")
            if case == "camera":
                browser.wait_for("run.robots.has('r0') && run.robots.get('r0').t.length > 0")
                browser.eval("openCamera('cam0'), true")  # r0 starts and drives in cam0's footprint
            if case == "reloaded":
                time.sleep(3.0)
                browser.close()  # the page goes; its stream and camera interest with it
                browser = None
        time.sleep(2.0)  # past the start-up (the first full scan, the first move)
        before, t0 = cpu_by_thread(ns.pid), time.monotonic()
        updates0 = browser.eval("window.mintUpdates || 0") if browser else 0
        pictures0 = int(browser.eval("document.getElementById('cam-img').dataset.updates || 0")) if browser else 0
        after = before
        while time.monotonic() - t0 < seconds and ns.poll() is None:
            after = cpu_by_thread(ns.pid)
            time.sleep(0.2)
        wall = time.monotonic() - t0
        if ns.poll() is not None:
            raise RuntimeError(f"ns ended ({ns.returncode}) inside the window: " +
                               open(os.path.join(work, "ns.log")).read()[-2000:])
        updates = (browser.eval("window.mintUpdates || 0") - updates0) if browser else 0
        pictures = (int(browser.eval("document.getElementById('cam-img').dataset.updates || 0")) - pictures0
                    if browser else 0)
    finally:
        if browser:
            browser.close()
        if ns.poll() is None:
            ns.kill()
            ns.wait()
    shutil.rmtree(work, ignore_errors=True)
    # Threads that ended inside the window count with what they had at its start.
    view0, ns0 = totals(before)
    view1, ns1 = totals({**before, **after})
    return {"wall_s": round(wall, 2), "view_threads_cpu_s": round(view1 - view0, 3),
            "view_cpu_pct_of_core": round(100 * (view1 - view0) / wall, 2),
            "ns_cpu_pct_of_core": round(100 * (ns1 - ns0) / wall, 1),
            "page_updates_per_s": round(updates / wall, 2) if page else None,
            "camera_pictures_per_s": round(pictures / wall, 2) if case == "camera" else None}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bin_dir")
    ap.add_argument("--seconds", type=float, default=20.0, help="wall (= simulated, at 1x) seconds measured per case")
    ap.add_argument("--fraction", type=float, default=1.0, help="page update rate as a fraction of the tracking rate")
    ap.add_argument("--json")
    args = ap.parse_args()
    args.bin_dir = os.path.abspath(args.bin_dir)
    names = {"closed": "view, page closed (1x)", "open": "view, page open (1x)",
             "camera": "page open + camera panel", "reloaded": "page opened, then closed"}
    rows = {names[c]: run(args.bin_dir, args.seconds, c, args.fraction) for c in names}
    print(f"examples/diamond.tcl at 1x, {args.seconds:.0f} s windows; % of one core")
    print(f"{'case':26} {'wall s':>7} {'view threads cpu s':>19} {'view %':>7} {'ns %':>6} {'page updates/s':>15} "
          f"{'camera pics/s':>14}")
    for name, r in rows.items():
        upd = "" if r["page_updates_per_s"] is None else f"{r['page_updates_per_s']:.1f}"
        pics = "" if r["camera_pictures_per_s"] is None else f"{r['camera_pictures_per_s']:.2f}"
        print(f"{name:26} {r['wall_s']:7.1f} {r['view_threads_cpu_s']:19.3f} {r['view_cpu_pct_of_core']:7.2f} "
              f"{r['ns_cpu_pct_of_core']:6.1f} {upd:>15} {pics:>14}")
    open_row, closed_row = rows[names["open"]], rows[names["closed"]]
    print(f"the page open costs the run {open_row['ns_cpu_pct_of_core'] - closed_row['ns_cpu_pct_of_core']:+.1f} % "
          f"of a core over it closed (the view's threads: {open_row['view_cpu_pct_of_core']:.2f} %)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"script": "examples/diamond.tcl", "seconds": args.seconds, "fraction": args.fraction,
                       "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
