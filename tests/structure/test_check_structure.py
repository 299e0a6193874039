#!/usr/bin/env python3
"""The structure check fails on each thing it is there to catch (a small
made-up tree), and passes once the thing is baselined."""
import os
import subprocess
import sys
import tempfile

CHECK = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_structure.py")


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def run(root, baseline=None, build=None):
    cmd = [sys.executable, CHECK, "--source", root]
    if baseline:
        cmd += ["--baseline", baseline]
    if build:
        cmd += ["--build", build]
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def function(name, body_lines):
    return "int %s(int a) {\n%s  return a;\n}\n" % (name, "  a += 1;  // {\n" * body_lines)


def expect(cond, what, out):
    if not cond:
        print("FAIL: " + what + "\n" + out)
        sys.exit(1)


def main():
    with tempfile.TemporaryDirectory() as root:
        # A clean tree: short functions, a constructor with brace-initialised
        # members, includes downward only.
        write(root, "common/mint/a.hpp", "#pragma once\n")
        write(root, "roomba/r.cc", '#include "mint/a.hpp"\n#include "testbed/testbed_config.hpp"\n'
              "struct S { S(int x); int a_; int b_; };\nS::S(int x) : a_{x}, b_(x) {\n  a_ += 1;\n}\n" +
              function("short_one", 70))
        code, out = run(root)
        expect(code == 0, "a clean tree passes", out)

        # Upward include (roomba -> mobility-agent), a sibling include (tracker -> roomba).
        write(root, "roomba/up.cc", '#include "mobility-agent/agent.hpp"\n')
        code, out = run(root)
        expect(code == 1 and "roomba/up.cc:1" in out and "mobility-agent" in out, "an upward include fails", out)
        os.remove(os.path.join(root, "roomba/up.cc"))
        write(root, "tracker/t.cc", '#include "roomba/driver.hpp"\n')
        code, out = run(root)
        expect(code == 1 and "tracker/t.cc:1" in out, "a sibling include fails", out)
        os.remove(os.path.join(root, "tracker/t.cc"))
        # ... also from a lower module's tests (they link what the module links).
        write(root, "tracker/server/tests/x_test.cc", '#include "mobility-agent/closed_loop_testbed.hpp"\n')
        code, out = run(root)
        expect(code == 1 and "x_test.cc" in out, "an upward include from a test fails", out)
        os.remove(os.path.join(root, "tracker/server/tests/x_test.cc"))

        # A long function (braces in comments and strings do not count), a long file.
        write(root, "roomba/long.cc", 'const char* s = "}}}";\n' + function("too_long", 85))
        code, out = run(root)
        expect(code == 1 and "too_long" in out and "roomba/long.cc:2" in out, "a long function fails", out)
        write(root, "roomba/big.cc", "".join(function("f%d" % i, 8) for i in range(70)))
        code, out = run(root)
        expect(code == 1 and "roomba/big.cc: 7" in out, "a long file fails", out)
        # Tests are not measured.
        write(root, "roomba/tests/long_test.cc", function("long_test", 200))

        # Baselined, they pass; a baseline entry that is fine now is reported.
        baseline = os.path.join(root, "baseline.txt")
        with open(baseline, "w") as f:
            f.write("function roomba/long.cc too_long\nfile roomba/big.cc\nfunction roomba/r.cc gone\n")
        code, out = run(root, baseline)
        expect(code == 0 and "'function roomba/r.cc gone' is within the limits" in out, "baselined items pass", out)

        # A daemon that links the agent fails (link.txt as CMake writes it).
        build = os.path.join(root, "build")
        write(build, "mobility-agent/CMakeFiles/mint_agent.dir/flags.make", "")
        write(build, "common/testbed/CMakeFiles/mint_testbed_config.dir/flags.make", "")
        write(build, "tracker/calibrate/CMakeFiles/mint-calibrate.dir/link.txt",
              "c++ main.o -o mint-calibrate ../../lib/libmint_testbed_config.a\n")
        write(build, "tracker/server/CMakeFiles/mint-camera-server.dir/link.txt",
              "c++ main.o -o mint-camera-server ../../lib/libmint_testbed_config.a ../../lib/libmint_agent.a\n")
        code, out = run(root, baseline, build)
        expect(code == 1 and "mint-camera-server links mint_agent" in out and "mint-calibrate links" not in out,
               "a daemon linking the agent fails", out)
    print("ok")


if __name__ == "__main__":
    main()
