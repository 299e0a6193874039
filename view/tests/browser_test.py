"""The browser view tested in Debian's headless chromium (./mint test).

  browser_test.py replay BIN_DIR SHOTS_DIR   a finished run: mint-view, robots
                                             read back from the SVG at chosen times
  browser_test.py live BIN_DIR SHOTS_DIR     examples/diamond.tcl live with
                                             MINT_VIEW: r0 drawn along the diamond,
                                             its planned path, pacing, stop
  browser_test.py remote BIN_DIR SHOTS_DIR   the same against a separate mint-agent
                                             (the stop must reach the agent's robots)
  browser_test.py latch BIN_DIR SHOTS_DIR    the stop latching through the script's
                                             next moves (view/tests/shuttle.tcl asks
                                             for one 0.5 s after each move ends)

BIN_DIR holds ns, mint-agent and mint-view; screenshots are kept in
SHOTS_DIR. Each runs in a scratch directory."""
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
EXAMPLES = os.path.normpath(os.path.join(HERE, "..", "..", "examples"))
DIAMOND = os.path.join(EXAMPLES, "diamond.tcl")
# diamond.tcl's corners in arena inches (8 m per inch, origin 0), r0 starting at the last.
CORNERS_IN = [(837.6 / 8, 112.0 / 8), (1077.6 / 8, 822.4 / 8), (328.0 / 8, 822.4 / 8), (88.0 / 8, 112.0 / 8)]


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
        browser.screenshot(os.path.join(shots, "latch.png"))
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


def distance_to_segment(p, a, b):
    ax, ay, bx, by = a[0], a[1], b[0], b[1]
    length2 = (bx - ax) ** 2 + (by - ay) ** 2
    f = max(0.0, min(1.0, ((p[0] - ax) * (bx - ax) + (p[1] - ay) * (by - ay)) / length2)) if length2 else 0.0
    return math.hypot(ax + f * (bx - ax) - p[0], ay + f * (by - ay) - p[1])


def off_diamond(p):
    """How far a point is from the diamond's edges, in inches."""
    return min(distance_to_segment(p, CORNERS_IN[i - 1], CORNERS_IN[i]) for i in range(4))


def plan_on_page(browser, robot):
    """The dashed planned path drawn for `robot`: its points in arena inches."""
    text = browser.eval(f"""(() => {{ const p = document.querySelector("#layer-requests polyline.plan[data-robot='{robot}']");
                           return p ? p.getAttribute('points') : null; }})()""")
    if not text:
        return None
    height = browser.eval("run.header.arena.height_in")
    return [(float(x), height - float(y)) for x, y in (pt.split(",") for pt in text.split())]


def start_agent(bin_dir, work):
    """A separate mint-agent on the diamond's testbed, as tests/tcl/remote_agent.sh starts one."""
    endpoint = f"ipc://{work}/agent.sock"
    testbed = os.path.join(work, "testbed-remote.yaml")
    with open(os.path.join(EXAMPLES, "testbed-virtual.yaml")) as f:
        text = f.read()
    with open(testbed, "w") as f:
        f.write(text + f"\nagent: {endpoint}\n")
    log = open(os.path.join(work, "agent.log"), "w")
    agent = subprocess.Popen([os.path.join(bin_dir, "mint-agent"), "--testbed", testbed, "--bind", endpoint],
                             cwd=EXAMPLES, stdout=log, stderr=log)
    deadline = time.monotonic() + 30
    while not os.path.exists(os.path.join(work, "agent.sock")):
        if agent.poll() is not None or time.monotonic() > deadline:
            fail("mint-agent did not start: " + open(os.path.join(work, "agent.log")).read()[-2000:])
        time.sleep(0.1)
    return agent, testbed


def live_diamond(bin_dir, shots, work, remote=False):
    """examples/diamond.tcl live (as ./mint run examples/diamond.tcl --view
    runs it): r0 drawn along the diamond with its planned path dashed to the
    next corner, STOP halting it mid-leg until Resume, all in mint.jsonl."""
    agent, args = None, []
    if remote:
        agent, testbed = start_agent(bin_dir, work)
        args = [testbed]
    browser = cdp.Browser()
    env = dict(os.environ, MINT_OUT_DIR=work, MINT_SCRIPT_DIR=EXAMPLES, MINT_VIEW="127.0.0.1:0",
               MINT_VIEW_PACE="pause")
    log = open(os.path.join(work, "ns.log"), "w")
    ns = subprocess.Popen([os.path.join(bin_dir, "ns"), DIAMOND] + args, cwd=work, env=env, stdout=log, stderr=log)
    samples = []
    prefix = "remote" if remote else "live"

    def sample():
        r0 = r0_on_page(browser)
        samples.append((sim_time(browser), r0["x"], r0["y"]))
        return r0

    def run_until(expression, what, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            sample()
            if browser.eval(expression):
                return
            time.sleep(0.2)
        raise TimeoutError(f"page never showed: {what}")

    try:
        url = wait_for_file(os.path.join(work, "view.url"), ns, 120)
        browser.open(url)
        browser.wait_for("document.body.dataset.ready === '1'", what="the page loaded the live run")
        check(browser.eval("document.getElementById('mode').textContent").startswith("live"), "the page says live")
        click(browser, "#pace-box button[data-pace='realtime']")
        run_until("document.getElementById('arena').dataset.t > 6.0", "t passing 6 s", 60)
        plan = plan_on_page(browser, "r0")
        check(plan is not None and math.hypot(plan[-1][0] - CORNERS_IN[0][0], plan[-1][1] - CORNERS_IN[0][1]) < 0.5,
              f"r0's planned path is drawn dashed to the first corner (ends at {plan and plan[-1]})")
        # The camera panel: a click on r0 asks the run for the ROIs its camera searched.
        browser.eval("document.querySelector(\"#layer-robots .robot[data-robot='r0']\").dispatchEvent(new MouseEvent('click')), true")
        if remote:
            text = browser.wait_for("document.getElementById('cam-text').textContent.includes('mint-agent') && "
                                    "document.getElementById('cam-text').textContent", what="the camera panel's reason")
            check(True, f"the camera panel says why it has nothing: {text}")
        else:
            browser.wait_for("Number(document.getElementById('cam-img').dataset.updates || 0) >= 2", timeout=20,
                             what="the camera panel's ROI image, twice")
            camera = browser.eval("document.getElementById('cam-name').textContent")
            kind = browser.eval(f"fetch(api('/api/camera?id={camera}')).then((r) => r.headers.get('content-type'))")
            size = browser.eval("document.getElementById('cam-img').naturalWidth")
            check(kind == "image/jpeg" and size == 640, f"the camera panel shows {camera}'s ROIs ({kind}, {size} px wide)")
        browser.screenshot(os.path.join(shots, prefix + ".png"))
        click(browser, "#cam-close")
        click(browser, "#pace-box button[data-pace='fast']")
        # Second leg under way (its plan ends at the second corner): back to 1x, then STOP.
        run_until(f"""(() => {{ const p = document.querySelector("#layer-requests polyline.plan[data-robot='r0']");
                      if (!p) return false; const pts = p.getAttribute('points').split(' ');
                      const [x, y] = pts[pts.length - 1].split(',').map(Number);
                      return Math.hypot(x - {CORNERS_IN[1][0]}, run.header.arena.height_in - y - {CORNERS_IN[1][1]}) < 0.5
                             && Math.hypot(run.robots.get('r0').x.at(-1) - {CORNERS_IN[0][0]},
                                           run.robots.get('r0').y.at(-1) - {CORNERS_IN[0][1]}) > 8; }})()""",
                  "r0 on its second leg", 90)
        click(browser, "#pace-box button[data-pace='realtime']")
        click(browser, "#stop")
        browser.wait_for("!document.getElementById('latch').hidden", timeout=10, what="the stop latch shown")
        time.sleep(0.5)  # the cycle that stops it, and the robot's last report
        held, t_held = sample(), sim_time(browser)
        time.sleep(2.5)
        now = sample()
        drift = math.hypot(now["x"] - held["x"], now["y"] - held["y"])
        check(sim_time(browser) > t_held + 1.5 and drift < 0.5,
              f"stopped, r0 stays put from t = {t_held:.2f} to {sim_time(browser):.2f} (drift {drift:.3f} in)")
        check(now["halted"], "the page rings the stopped robots")
        browser.screenshot(os.path.join(shots, prefix + "-stopped.png"))
        click(browser, "#resume")
        browser.wait_for("document.getElementById('latch').hidden", timeout=10, what="the latch lifted")
        click(browser, "#pace-box button[data-pace='fast']")
        while ns.poll() is None and len(samples) < 2000:
            sample()
            time.sleep(0.2)
        check(ns.wait(timeout=240) == 0, "the run finished (ns exit 0) once paced fast")
    finally:
        browser.close()
        if ns.poll() is None:
            ns.kill()
            ns.wait()
        if agent:
            agent.terminate()
            agent.wait(timeout=20)
    worst = max(off_diamond((x, y)) for _, x, y in samples)
    check(len(samples) > 20 and worst < 3.0,
          f"r0 drawn on the diamond's edges in all {len(samples)} samples (at most {worst:.2f} in off)")
    near_corner = min(math.hypot(x - CORNERS_IN[0][0], y - CORNERS_IN[0][1]) for _, x, y in samples)
    check(near_corner < 2.0, f"the page showed r0 at the first corner (within {near_corner:.2f} in)")
    records = read_log(work)
    plans = [r for r in records if r["type"] == "plan" and r["robot"] == "r0"]
    targets = [tuple(v / 8 for v in p["waypoints_m"][-1]) for p in plans]
    check(len(plans) >= 2 and all(min(math.hypot(t[0] - c[0], t[1] - c[1]) for c in CORNERS_IN) < 0.1 for t in targets),
          f"mint.jsonl has {len(plans)} r0 plan records, each ending at a corner")
    outcomes = {r["id"]: r for r in records if r["type"] == "outcome"}
    stops = [o for o in outcomes.values() if o["robot"] == "r0" and o["reason"] == "operator stop"]
    check(len(stops) == 1, f"the leg driving at the stop ended 'operator stop' at t = {stops and stops[0]['t']}")
    resumed = [r for r in records
               if r["type"] == "event" and r["kind"] == "operator" and r["detail"].startswith("resumed")]
    operator = [(r["t"], r["detail"]) for r in records if r["type"] == "event" and r["kind"] == "operator"]
    check(len(resumed) == 1 and resumed[0]["t"] > stops[0]["t"], f"the resume is in mint.jsonl after the stop {operator}")
    latched = [r for r in records if r["type"] == "pose" and r["robot"] == "r0"
               and stops[0]["t"] + 0.1 <= r["t"] <= resumed[0]["t"]]
    spread = max((math.hypot(p["x_in"] - latched[0]["x_in"], p["y_in"] - latched[0]["y_in"]) for p in latched),
                 default=0.0)
    check(spread < 0.5, f"r0's {len(latched)} tracked poses while latched stay within {spread:.3f} in")
    if remote:
        agent_log = open(os.path.join(work, "agent.log")).read()
        check("operator stop by browser view" in agent_log, "the stop reached mint-agent (its log says so)")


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
    browser.screenshot(os.path.join(shots, "latch-stopped.png"))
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
    # Until the operator's Resume: a move still driving when the run ends
    # later is stopped by the exit ("operator stop by exit"), not refused.
    resumed = [r["t"] for r in records if r["type"] == "event" and r.get("kind") == "operator"
               and r.get("detail", "").startswith("resumed by")]
    check(len(resumed) >= 1, "the log records the operator's Resume")
    requests = [r for r in records if r["type"] == "request" and r["robot"] == "r0"]
    stopped = [q for q in requests if q["id"] in outcomes and outcomes[q["id"]]["reason"] == "operator stop"
               and q["t"] <= resumed[0]]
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
        {"replay": replay, "latch": live, "live": live_diamond,
         "remote": lambda b, s, w: live_diamond(b, s, w, remote=True)}[mode](bin_dir, shots, work)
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
