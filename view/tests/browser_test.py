"""The browser view tested in Debian's headless chromium (./mint test).

  browser_test.py replay BIN_DIR SHOTS_DIR   a finished run: mint-view, robots
                                             read back from the SVG at chosen times
  browser_test.py live BIN_DIR SHOTS_DIR     a running virtual experiment with
                                             MINT_VIEW: live updates, pacing, stop

BIN_DIR holds ns and mint-view; screenshots are kept in SHOTS_DIR. Both run
view/tests/shuttle.tcl in a scratch directory."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "shuttle.tcl")


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)
    print("ok: " + message)


def read_log(run_dir):
    with open(os.path.join(run_dir, "mint.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


def expected_pose(records, robot, t):
    """Where the page must draw `robot` at time t: the last pose at or before
    t, interpolated towards the next one when they are under 1 s apart."""
    poses = [r for r in records if r["type"] == "pose" and r["robot"] == robot]
    before = [p for p in poses if p["t"] <= t]
    if not before:
        start = next(r for r in records if r["type"] == "testbed")
        s = next(x for x in start["robots"] if x["id"] == robot)["start"]
        return s[0], s[1]
    p = before[-1]
    later = [q for q in poses if q["t"] > p["t"]]
    if later and later[0]["t"] - p["t"] < 1.0:
        q = later[0]
        f = (t - p["t"]) / (q["t"] - p["t"])
        return p["x_in"] + f * (q["x_in"] - p["x_in"]), p["y_in"] + f * (q["y_in"] - p["y_in"])
    return p["x_in"], p["y_in"]


def robots_on_page(browser):
    return browser.eval("""[...document.querySelectorAll('#layer-robots .robot')].map((g) => ({
        id: g.dataset.robot, x: Number(g.dataset.x), y: Number(g.dataset.y), state: g.dataset.state,
        halted: g.classList.contains('halted')}))""")


def run_ns(bin_dir, work, env_extra, stop_s):
    env = dict(os.environ, MINT_OUT_DIR=work, MINT_SCRIPT_DIR=HERE, SHUTTLE_STOP_S=str(stop_s), **env_extra)
    log = open(os.path.join(work, "ns.log"), "w")
    return subprocess.Popen([os.path.join(bin_dir, "ns"), SCRIPT], cwd=work, env=env, stdout=log, stderr=log)


def wait_for_file(path, proc, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(path) and open(path).read().strip():
            return open(path).read().strip()
        if proc.poll() is not None:
            fail(f"{proc.args[0]} exited ({proc.returncode}) before writing {path}")
        time.sleep(0.1)
    fail(f"no {path} after {timeout} s")


def replay(bin_dir, shots, work):
    ns = run_ns(bin_dir, work, {}, 12.0)
    check(ns.wait(timeout=300) == 0, "the shuttle run finished (ns exit 0)")
    records = read_log(work)
    header = records[0]
    url_file = os.path.join(work, "replay.url")
    server = subprocess.Popen([os.path.join(bin_dir, "mint-view"), work, "--port", "0", "--url-file", url_file],
                              stderr=subprocess.DEVNULL)
    browser = None
    try:
        url = wait_for_file(url_file, server, 20)
        browser = cdp.Browser()
        t1, t2 = 4.0, 9.0
        browser.open(url + f"?t={t1}")
        browser.wait_for("document.body.dataset.ready === '1'", what="the page loaded the run")
        check(browser.eval("document.getElementById('mode').textContent") == "replay", "the page says replay")
        drawn = robots_on_page(browser)
        check(len(drawn) == len(header["robots"]), f"{len(header['robots'])} robots drawn")
        for when in (t1, t2):
            if when == t2:  # the slider, as a person drags it
                browser.eval(f"""(() => {{ const s = document.getElementById('slider'); s.value = '{t2}';
                                 s.dispatchEvent(new Event('input')); return true; }})()""")
            check(abs(float(browser.eval("document.getElementById('arena').dataset.t")) - when) < 1e-6,
                  f"the page shows t = {when}")
            for robot in robots_on_page(browser):
                ex, ey = expected_pose(records, robot["id"], when)
                err = math.hypot(robot["x"] - ex, robot["y"] - ey)
                check(err < 0.01, f"{robot['id']} at t = {when} drawn at ({robot['x']:.2f}, {robot['y']:.2f}) in, "
                                  f"log says ({ex:.2f}, {ey:.2f}) (off by {err:.4f} in)")
        r0_t1 = expected_pose(records, "r0", t1)
        r0_t2 = expected_pose(records, "r0", t2)
        check(math.hypot(r0_t1[0] - r0_t2[0], r0_t1[1] - r0_t2[1]) > 5, "the slider moved r0 (it shuttles)")
        links = browser.eval("document.querySelectorAll('#layer-links line').length")
        print(f"info: {links} radio links drawn at t = {t2}")
        browser.eval("document.querySelector('#layer-robots .robot').dispatchEvent(new MouseEvent('click')), true")
        rows = browser.eval("document.querySelectorAll('#moves tbody tr').length")
        check(rows > 0, f"clicking a robot lists its moves ({rows})")
        browser.screenshot(os.path.join(shots, "replay.png"))
    finally:
        if browser:
            browser.close()
        server.terminate()
        server.wait(timeout=10)


def click(browser, selector):
    browser.eval(f"document.querySelector({json.dumps(selector)}).click(), true")


def sim_time(browser):
    return float(browser.eval("document.getElementById('arena').dataset.t"))


def live(bin_dir, shots, work):
    browser = cdp.Browser()  # first: chromium takes seconds to start on a loaded machine
    ns = run_ns(bin_dir, work, {"MINT_VIEW": "127.0.0.1:0", "MINT_VIEW_PACE": "pause"}, 25.0)
    try:
        url = wait_for_file(os.path.join(work, "view.url"), ns, 120)
        browser.open(url)
        browser.wait_for("document.body.dataset.ready === '1'", what="the page loaded the live run")
        check(browser.eval("document.getElementById('mode').textContent").startswith("live"), "the page says live")
        browser.wait_for("document.querySelector('#pace-box button.active') && "
                         "document.querySelector('#pace-box button.active').dataset.pace === 'pause'",
                         what="pace: pause")
        held = sim_time(browser)
        time.sleep(1.0)
        check(sim_time(browser) == held and held < 0.2, f"paused, the run holds at t = {held}")
        click(browser, "#pace-box button[data-pace='realtime']")
        start = robots_on_page(browser)
        browser.wait_for("document.getElementById('arena').dataset.t > 3.0", timeout=30, what="t passing 3 s")
        wall0, t0 = time.monotonic(), sim_time(browser)
        time.sleep(2.0)
        rate = (sim_time(browser) - t0) / (time.monotonic() - wall0)
        # Never faster than the wall clock; slower only when the machine cannot keep up.
        check(0.2 < rate < 1.25, f"at 1x the page's clock runs at {rate:.2f} simulated s per wall s")
        now = {r["id"]: r for r in robots_on_page(browser)}
        moved = math.hypot(now["r0"]["x"] - start[0]["x"], now["r0"]["y"] - start[0]["y"])
        check(moved > 3.0, f"the live page shows r0 driving ({moved:.1f} in so far)")
        browser.screenshot(os.path.join(shots, "live.png"))
        operator_stop(browser, shots)
        click(browser, "#pace-box button[data-pace='fast']")
        check(ns.wait(timeout=240) == 0, "the run finished (ns exit 0) once paced fast")
        browser.wait_for("document.getElementById('mode').textContent === 'live: ended' || "
                         "document.getElementById('status').textContent.includes('interrupted')",
                         timeout=20, what="the page noticing the end")
    finally:
        browser.close()
        if ns.poll() is None:
            ns.kill()
            ns.wait()
    check_stop_in_log(read_log(work))


def r0_on_page(browser):
    return next(r for r in robots_on_page(browser) if r["id"] == "r0")


def operator_stop(browser, shots):
    """STOP on the page halts r0 and keeps it halted through the script's
    next moves (one asked for 0.5 s after each move ends) until Resume."""
    click(browser, "#stop")
    browser.wait_for("!document.getElementById('latch').hidden", timeout=10, what="the stop latch shown")
    time.sleep(0.5)  # the cycle that stops it, and the robot's last report
    held = r0_on_page(browser)
    t_held = sim_time(browser)
    time.sleep(3.0)  # at 1x: the script asks for moves about every 0.5 s meanwhile
    now = r0_on_page(browser)
    drift = math.hypot(now["x"] - held["x"], now["y"] - held["y"])
    check(sim_time(browser) > t_held + 2.0 and drift < 0.5,
          f"stopped, r0 stays put from t = {t_held:.2f} to {sim_time(browser):.2f} (drift {drift:.3f} in)")
    check(now["halted"], "the page rings the stopped robots")
    browser.screenshot(os.path.join(shots, "live-stopped.png"))
    click(browser, "#resume")
    browser.wait_for("document.getElementById('latch').hidden", timeout=10, what="the latch lifted")
    browser.wait_for(f"(() => {{ const g = document.querySelector(\"#layer-robots .robot[data-robot='r0']\");"
                     f" return Math.hypot(g.dataset.x - {now['x']}, g.dataset.y - {now['y']}) > 3; }})()",
                     timeout=30, what="r0 driving again after Resume")
    print("ok: after Resume r0 drives again")


def check_stop_in_log(records):
    """mint.jsonl: the move in progress ended "operator stop", the moves the
    script asked for while latched were refused the same way, r0 did not
    move meanwhile, and a move after Resume arrived."""
    outcomes = {r["id"]: r for r in records if r["type"] == "outcome"}
    requests = [r for r in records if r["type"] == "request" and r["robot"] == "r0"]
    stopped = [q for q in requests if q["id"] in outcomes and outcomes[q["id"]]["reason"] == "operator stop"]
    check(len(stopped) >= 3, f"{len(stopped)} r0 moves ended 'operator stop' (the one driving, then the refused)")
    first_end = outcomes[stopped[0]["id"]]["t"]
    check(stopped[0]["t"] < first_end, f"the move driving at the stop ended at t = {first_end}")
    refused = stopped[1:]
    check(all(outcomes[q["id"]]["t"] == q["t"] for q in refused),
          f"the {len(refused)} moves asked for while latched were refused at once")
    last_refused = refused[-1]["t"]
    poses = [r for r in records if r["type"] == "pose" and r["robot"] == "r0"
             and first_end + 0.1 <= r["t"] <= last_refused]
    spread = max(math.hypot(p["x_in"] - poses[0]["x_in"], p["y_in"] - poses[0]["y_in"]) for p in poses)
    check(len(poses) >= 3 and spread < 0.5,  # a robot standing still is re-measured only now and then
          f"r0's {len(poses)} tracked poses while latched stay within {spread:.3f} in")
    later = [q for q in requests if q["t"] > last_refused and q["id"] in outcomes]
    check(any(outcomes[q["id"]]["arrived"] for q in later), "a move asked for after Resume arrived")


def main():
    mode, bin_dir, shots = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(shots, exist_ok=True)
    work = tempfile.mkdtemp(prefix=f"mint-view-{mode}-")
    try:
        {"replay": replay, "live": live}[mode](bin_dir, shots, work)
    except (TimeoutError, RuntimeError) as e:
        ns_log = os.path.join(work, "ns.log")
        if os.path.exists(ns_log):
            print(open(ns_log).read()[-3000:])
        fail(str(e))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("PASS")


if __name__ == "__main__":
    main()
