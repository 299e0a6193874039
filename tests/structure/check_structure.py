#!/usr/bin/env python3
"""The structure check of issue 10 (a ctest; python3 stdlib only).

Fails when
  * a lower module includes a higher one's header (or a sibling's), by the
    dependency order common -> proto -> testbed config -> {roomba, tracker,
    planning, radio} -> mobility-agent -> view -> ns2-mint, read from the
    #include lines of every C++ file (tests included: a test links what its
    module links);
  * mint-camera-server or mint-calibrate link a library of a module they do
    not run (read from the link.txt CMake generated in the build tree);
  * a source file (C++, not a test, not generated) is over 700 lines or a
    function in one is over 80 lines (counted from its opening brace to its
    closing one, by brace matching on the code without comments and strings).
Items listed in baseline.txt (today's, including includes against the
order) pass: the list only shrinks; a listed item that is now fine is
reported so the entry can be removed.

Usage: check_structure.py --source DIR [--build DIR] [--baseline FILE]
       [--write-baseline]
"""
import argparse
import os
import re
import sys

MAX_FILE_LINES = 700
MAX_FUNCTION_LINES = 80
CXX_EXT = (".cc", ".cpp", ".hpp", ".h")
SKIP_DIRS = {"build", ".git", "patches", "node_modules"}

# Module of a source path (longest prefix first) and its level; a file may
# include its own module's headers and those of strictly lower levels.
MODULES = [
    ("common/testbed/", "testbed", 2),
    ("common/", "common", 0),
    ("tests/support/", "test-support", 0),
    ("proto/", "proto", 1),
    ("mobility-agent/planning/", "planning", 3),
    ("roomba/", "roomba", 3),
    ("tracker/", "tracker", 3),
    ("radio/", "radio", 3),
    ("mobility-agent/", "mobility-agent", 4),
    ("view/", "view", 5),  # the browser view drives the agent's operator stop and reads its types
    ("ns2-mint/", "ns2-mint", 6),
]
# How an #include spells a module's headers (the include roots are the
# project root and common/).
INCLUDE_PREFIXES = [
    ("testbed/", "common/testbed/"),
    ("mint/", "common/mint/"),
    ("mint.pb.h", "proto/"),
]
# The daemons that read the testbed file but run neither the agent nor the
# robots: the modules whose libraries they must not link.
DAEMON_FORBIDDEN = {
    "mint-camera-server": {"mobility-agent", "planning", "roomba", "ns2-mint", "view", "radio"},
    "mint-calibrate": {"mobility-agent", "planning", "roomba", "ns2-mint", "view", "radio"},
}


def module_of(rel):
    for prefix, name, level in MODULES:
        if rel.startswith(prefix):
            return name, level
    return None, None


def included_path(spelled):
    for prefix, real in INCLUDE_PREFIXES:
        if spelled == prefix or spelled.startswith(prefix) and prefix.endswith("/"):
            return real + spelled[len(prefix):] if prefix.endswith("/") else real
    return spelled


def source_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS and not d.startswith("."))
        for f in sorted(filenames):
            if f.endswith(CXX_EXT):
                full = os.path.join(dirpath, f)
                yield os.path.relpath(full, root), full


def is_test_or_generated(rel):
    parts = rel.split("/")
    return ("tests" in parts or "test" in parts or ".pb." in rel or rel.startswith("ns2-mint/ns/ns-")
            or parts[0] == "tests")


INCLUDE_RE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)


def check_includes(root):
    """'include PATH HEADER' -> message, for each include against the order."""
    problems = {}
    for rel, full in source_files(root):
        mod, level = module_of(rel)
        if mod is None:
            continue
        with open(full, encoding="utf-8", errors="replace") as f:
            text = f.read()
        for m in INCLUDE_RE.finditer(text):
            target_mod, target_level = module_of(included_path(m.group(1)))
            if target_mod is None or target_mod == mod:
                continue
            if target_level >= level:
                line = text.count("\n", 0, m.start()) + 1
                problems["include %s %s" % (rel, m.group(1))] = (
                    "%s:%d: %s (level %d) includes %s's header \"%s\" (level %d): the dependency order is "
                    "common -> proto -> testbed config -> {roomba, tracker, planning, radio} -> "
                    "mobility-agent -> view -> ns2-mint" % (rel, line, mod, level, target_mod, m.group(1), target_level))
    return problems


def library_modules(build):
    """Library name -> module, from where CMake put each target's directory."""
    libs = {}
    for dirpath, dirnames, _ in os.walk(build):
        dirnames[:] = [d for d in dirnames if d not in ("ns-2.35", "Testing")]
        if os.path.basename(dirpath) != "CMakeFiles":
            continue
        src_rel = os.path.relpath(os.path.dirname(dirpath), build)
        mod, _ = module_of(src_rel + "/")
        for d in dirnames:
            if d.endswith(".dir"):
                libs[d[:-4]] = mod
    return libs


def check_links(build):
    problems = []
    libs = library_modules(build)
    for exe, forbidden in DAEMON_FORBIDDEN.items():
        link_txt = None
        for dirpath, dirnames, filenames in os.walk(build):
            dirnames[:] = [d for d in dirnames if d not in ("ns-2.35", "Testing")]
            if dirpath.endswith(os.path.join("CMakeFiles", exe + ".dir")) and "link.txt" in filenames:
                link_txt = os.path.join(dirpath, "link.txt")
        if link_txt is None:
            problems.append("%s: no link.txt in %s (is it built?)" % (exe, build))
            continue
        with open(link_txt) as f:
            linked = set(re.findall(r"lib(mint_[A-Za-z0-9_]+)\.(?:a|so)\b", f.read()))
        for lib in sorted(linked):
            if libs.get(lib) in forbidden:
                problems.append("%s links %s (module %s), which it does not run (%s)" %
                                (exe, lib, libs[lib], os.path.relpath(link_txt, build)))
    return problems


def strip_code(text):
    """Comments, string and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n else ""))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


CONTAINER_RE = re.compile(r"^\s*(template\s*<.*>\s*)?(namespace|class|struct|union|enum|extern)\b", re.S)
CONTROL_RE = re.compile(r"^\s*(if|for|while|switch|catch|do|else|try)\b")
NAME_RE = re.compile(r"(~?[A-Za-z_][\w:]*(?:::~?[A-Za-z_]\w*)*|operator\s*[^\s(]+(?:\(\))?)\s*\($")


def function_name(head):
    depth, cut = 0, None
    for k, ch in enumerate(head):
        if ch in "<":
            depth += 1
        elif ch in ">":
            depth = max(0, depth - 1)
        elif ch == "(" and depth == 0:
            cut = k
            break
    if cut is None:
        return None
    m = NAME_RE.search(head[:cut + 1].rstrip())
    return re.sub(r"\s+", "", m.group(1)) if m else "(lambda)"


def long_functions(text, limit):
    """(name, first line, lines) of functions longer than limit lines."""
    code = "\n".join("" if l.lstrip().startswith("#") else l for l in strip_code(text).split("\n"))
    found = []
    head_start, i, n = 0, 0, len(code)
    while i < n:
        c = code[i]
        if c in ";}":
            head_start = i + 1
        elif c == "{":
            head = code[head_start:i]
            if CONTAINER_RE.match(head) and "(" not in head.split("{")[0] or head.strip() == "" or "=" in head and "(" not in head:
                head_start = i + 1
            elif "(" in head and not CONTROL_RE.match(head):
                # A member brace-initialiser in a constructor's list: part of the head.
                if re.search(r"\)\s*(noexcept\s*)?:\s*[^;]*[\w>]\s*$", head) and not head.rstrip().endswith(")"):
                    i = matching_brace(code, i)
                    i += 1
                    continue
                end = matching_brace(code, i)
                first = code.count("\n", 0, i) + 1
                last = code.count("\n", 0, end) + 1
                if last - first + 1 > limit:
                    found.append((function_name(head.strip()) or "(unnamed)", first, last - first + 1))
                i = end
                head_start = i + 1
            else:
                head_start = i + 1
        i += 1
    return found


def matching_brace(code, i):
    depth = 0
    for j in range(i, len(code)):
        if code[j] == "{":
            depth += 1
        elif code[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(code) - 1


def measure_sizes(root):
    """Entries 'file PATH' and 'function PATH NAME' over the limits, with their sizes."""
    entries = {}
    for rel, full in source_files(root):
        if module_of(rel)[0] is None or is_test_or_generated(rel):
            continue
        with open(full, encoding="utf-8", errors="replace") as f:
            text = f.read()
        lines = text.count("\n") + (0 if text.endswith("\n") else 1)
        if lines > MAX_FILE_LINES:
            entries["file %s" % rel] = "%s: %d lines (over %d)" % (rel, lines, MAX_FILE_LINES)
        for name, first, length in long_functions(text, MAX_FUNCTION_LINES):
            entries["function %s %s" % (rel, name)] = "%s:%d: function %s is %d lines (over %d)" % (
                rel, first, name, length, MAX_FUNCTION_LINES)
    return entries


def read_baseline(path):
    if not path or not os.path.exists(path):
        return set()
    with open(path) as f:
        return {l.strip() for l in f if l.strip() and not l.startswith("#")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--source", required=True)
    ap.add_argument("--build")
    ap.add_argument("--baseline")
    ap.add_argument("--write-baseline", action="store_true", help="write today's over-long items to --baseline")
    args = ap.parse_args()

    sizes = measure_sizes(args.source)
    sizes.update(check_includes(args.source))
    if args.write_baseline:
        with open(args.baseline, "w") as f:
            f.write("# Today's over-long files and functions and includes against the dependency order\n")
            f.write("# (tests/structure/check_structure.py). The list may only shrink: remove an entry\n")
            f.write("# when its file or function is split or the include is gone.\n")
            for key in sorted(sizes):
                f.write(key + "\n")
        print("wrote %d entries to %s" % (len(sizes), args.baseline))
        return 0

    problems = check_links(args.build) if args.build else []
    baseline = read_baseline(args.baseline)
    problems += [msg for key, msg in sorted(sizes.items()) if key not in baseline]
    for key in sorted(baseline - set(sizes)):
        print("note: baseline entry '%s' is within the limits now: remove it from %s" % (key, args.baseline))
    for p in problems:
        print("structure: " + p)
    print("structure: %d problem(s); %d baselined item(s) still over the limits" %
          (len(problems), len(baseline & set(sizes))))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
