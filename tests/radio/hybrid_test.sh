#!/usr/bin/env bash
# The hybrid experiments on the namespace rig (rig.sh), end to end:
#   hybrid_test.sh BIN relay   AODV's relay drives out of range and back: the
#                              route breaks and heals when the relay's real
#                              position leaves and re-enters range; on-time
#                              delivery within 0.15 of what the rig's channel
#                              implies;
#                              one daemon's clock 5 s off, corrected.
#   hybrid_test.sh BIN static  every node in range, lossless air: the same
#                              script fully simulated and hybrid finds the same
#                              routes and delivers >= 99 % in both; the radio
#                              daemons authenticate ns by the testbed's
#                              client_keys (CURVE + allow-list, as in a lab).
#   hybrid_test.sh BIN faults  a radio daemon killed mid-run: its node's frames
#                              drop and are reported, the experiment ends
#                              normally; a nonexistent interface and a daemon
#                              driving another interface than the file says
#                              are errors naming them.
# Exits 77 (ctest: skipped) with a message where namespaces cannot be made.
set -euo pipefail
bin=$(cd "${1:?usage: hybrid_test.sh BIN relay|static|faults}" && pwd)
case_name=${2:?usage: hybrid_test.sh BIN relay|static}
here=$(cd "$(dirname "$0")" && pwd)
if ! reason=$("$here/rig.sh" can-run 2>&1); then
  echo "SKIP: the hybrid rig needs network namespaces: $reason"
  exit 77
fi
work=$(mktemp -d /tmp/mint-hyb.XXXXXX)
cleanup() { "$here/rig.sh" down "$work" || true; [ -n "${KEEP:-}" ] || rm -rf "$work"; }
trap cleanup EXIT

# testbed FILE RADIOS(yes|no|curve) POSITIONS...: three robots r0..r2
# (curve: each radio's daemon_public_key and the file's client_keys, from
# make_keys).
testbed() {
  local file=$1 radios=$2; shift 2
  {
    [ "$radios" = curve ] && echo "client_keys: $work/keys/client"
    echo "arena: {width_in: 144, height_in: 120}"
    echo "scale: {sim_m_per_arena_in: 8.0, origin_sim_m: [0, 0]}"
    echo "cycle_ms: 50"
    echo "pose_source: ground-truth"
    echo "robots:"
    local i=0
    for start in "$@"; do
      local radio=""
      [ "$radios" = yes ] && radio=", radio: {daemon: \"ipc://$work/radiod-r$i\", interface: radio0}"
      [ "$radios" = curve ] && radio=", radio: {daemon: \"ipc://$work/radiod-r$i\", interface: radio0,
          daemon_public_key: $work/keys/radiod-r$i/radiod.public}"
      echo "  - {id: r$i, tag: \"builtin:$i\", link: virtual, protocol: sci, start: [$start]$radio}"
      i=$((i + 1))
    done
    echo "seed: 3"
  } > "$file"
}

make_keys() {  # the daemons' key pairs and ns's client identity, under $work/keys
  mkdir -p "$work/keys"
  "$bin/mint-radiod" --gen-client-keys "$work/keys/client" > /dev/null
  for i in 0 1 2; do "$bin/mint-radiod" --gen-curve-keys "$work/keys/radiod-r$i" > /dev/null; done
}

run_ns() {  # run_ns OUTDIR TESTBED MODE
  mkdir -p "$1"
  (cd "$1" && MINT_OUT_DIR="$1" timeout 120 "$bin/ns" "$here/relay.tcl" "$2" "$3" > ns.log 2>&1) || {
    cat "$1/ns.log"; echo "FAIL: ns did not finish the experiment"; exit 1; }
}

# delivered OUTDIR -> "sent received forwarders" of node 0's CBR to node 2
delivery() {
  awk '$1 == "s" && $3 == "_0_" && $4 == "AGT" && $7 == "cbr" { s++ }
       $1 == "r" && $3 == "_2_" && $4 == "AGT" && $7 == "cbr" { r++ }
       $1 == "f" && $4 == "RTR" && $7 == "cbr" { f[$3] = 1 }
       END { n = ""; for (k in f) n = n k; printf "%d %d %s\n", s, r, (n == "" ? "none" : n) }' "$1/trace.tr"
}

if [ "$case_name" = faults ]; then
  if "$bin/mint-radiod" --interface mint-nosuch0 --bind "ipc://$work/x" > "$work/nosuch.log" 2>&1; then
    echo "FAIL: mint-radiod started on a nonexistent interface"; exit 1
  fi
  grep -q "mint-nosuch0: no such network interface" "$work/nosuch.log" || { cat "$work/nosuch.log"; echo "FAIL: message"; exit 1; }
  echo "nonexistent interface: $(cat "$work/nosuch.log")"
  positions=("50, 60, 0" "70, 60, 0" "60, 77, 0")
  testbed "$work/hybrid.yaml" yes "${positions[@]}"
  # Under virtual time a hybrid testbed is refused, naming the scheduler to use.
  printf 'set ns [new Simulator]\nmint-testbed %s\n' "$work/hybrid.yaml" > "$work/virtual.tcl"
  if (cd "$work" && "$bin/ns" "$work/virtual.tcl" > "$work/virtual.log" 2>&1); then
    echo "FAIL: a hybrid testbed ran under virtual time"; exit 1
  fi
  grep -q 'use-scheduler RealTime' "$work/virtual.log" || { cat "$work/virtual.log"; echo "FAIL: message"; exit 1; }
  echo "virtual time: $(grep -o 'mint-testbed:.*' "$work/virtual.log" | head -1)"
  sed 's/interface: radio0}/interface: wlan9}/' "$work/hybrid.yaml" > "$work/wrong-if.yaml"
  "$here/rig.sh" up "$work" "$bin" r0,r1,r2 50 0
  mkdir -p "$work/wrong"
  if (cd "$work/wrong" && MINT_OUT_DIR="$work/wrong" timeout 60 "$bin/ns" "$here/relay.tcl" "$work/wrong-if.yaml" static > ns.log 2>&1); then
    echo "FAIL: ns ran with a radio daemon driving another interface"; exit 1
  fi
  grep -q "drives interface radio0, not wlan9" "$work/wrong/ns.log" || { cat "$work/wrong/ns.log"; echo "FAIL: message"; exit 1; }
  echo "wrong interface: $(grep -o 'mint-attach:.*' "$work/wrong/ns.log" | head -1)"
  # r2's daemon dies 5 s into the run (CBR from 1 s to 12 s).
  pid_r2=$(grep '^pid_r2=' "$work/rig.env" | cut -d= -f2)
  (sleep 6; kill -KILL "$pid_r2") &
  run_ns "$work/out" "$work/hybrid.yaml" static
  wait
  "$here/rig.sh" down "$work"
  read -r s r f < <(delivery "$work/out")
  echo "faults: $r of $s delivered with node 2's radio daemon killed mid-run"
  grep -q '"fault":"daemon silent"' "$work/out/radio.jsonl" || { echo "FAIL: no radio_fault record"; exit 1; }
  grep -q 'radio daemon .* silent' "$work/out/ns.log" || { echo "FAIL: no message on stderr"; exit 1; }
  awk -v s="$s" -v r="$r" 'BEGIN { exit !(s >= 40 && r > 0 && r < 0.8 * s) }' || { echo "FAIL: delivery $r of $s"; exit 1; }
  grep '"type":"radio_counters"' "$work/out/radio.jsonl"
  echo "faults: ok"
  exit 0
fi

if [ "$case_name" = static ]; then
  positions=("50, 60, 0" "70, 60, 0" "60, 77, 0")  # ~20 in apart: in range of each other, simulated and real
  make_keys
  testbed "$work/sim.yaml" no "${positions[@]}"
  testbed "$work/hybrid.yaml" curve "${positions[@]}"
  run_ns "$work/sim" "$work/sim.yaml" static
  RIG_CURVE_DIR="$work/keys" "$here/rig.sh" up "$work" "$bin" r0,r1,r2 50 0
  run_ns "$work/out" "$work/hybrid.yaml" static
  grep -q "serving with CURVE, 1 client key(s) allowed" "$work/radiod-r0.log" ||
    { cat "$work/radiod-r0.log"; echo "FAIL: the radio daemons did not serve with CURVE"; exit 1; }
  "$here/rig.sh" down "$work"
  read -r s1 r1 f1 < <(delivery "$work/sim")
  read -r s2 r2 f2 < <(delivery "$work/out")
  echo "simulated: $r1 of $s1 delivered, forwarded by: $f1"
  echo "hybrid:    $r2 of $s2 delivered, forwarded by: $f2"
  radio_lines=$(grep -c ' RAD ' "$work/out/trace.tr" || true)
  echo "hybrid: $radio_lines trace lines of frames that crossed a real radio"
  awk -v s="$s1" -v r="$r1" 'BEGIN { exit !(s >= 40 && r >= 0.99 * s) }' || { echo "FAIL: simulated delivery"; exit 1; }
  awk -v s="$s2" -v r="$r2" 'BEGIN { exit !(s >= 40 && r >= 0.99 * s) }' || { echo "FAIL: hybrid delivery"; exit 1; }
  [ "$f1" = "$f2" ] || { echo "FAIL: routes differ (forwarders '$f1' vs '$f2')"; exit 1; }
  [ "$radio_lines" -gt 0 ] || { echo "FAIL: no RAD lines in the hybrid trace"; exit 1; }
  grep -q '"type":"radio_lag"' "$work/out/radio.jsonl" || { echo "FAIL: no radio lag summary"; exit 1; }
  echo "static: ok"
  exit 0
fi

# relay: r0 and r2 90 in apart, r1 between them (45 in from each; range 50).
testbed "$work/hybrid.yaml" yes "20, 60, 0" "65, 60, 90" "110, 60, 180"
"$here/rig.sh" up "$work" "$bin" r0,r1,r2 50 0 "r2=5.0"
run_ns "$work/out" "$work/hybrid.yaml" relay
"$here/rig.sh" down "$work"
read -r sent received forwarders < <(delivery "$work/out")
echo "relay: $received of $sent delivered, forwarded by node(s) $forwarders"
tclsh8.6 - "$work" <<'TCL'
set work [lindex $argv end]
proc fail {msg} { puts "FAIL: $msg"; exit 1 }
set f [open $work/air-stats.json]; set stats [read $f]; close $f
# When the path 0 - 1 - 2 existed, from the rig's own record of reachability.
set up01 0; set up12 0; set path {}
foreach {- in pair t} [regexp -all -inline {\{"in_range":(true|false),"pair":"([^"]+)","t":([-0-9.eE+]+)\}} $stats] {
    if {$pair eq "r0-r1"} { set up01 [expr {$in eq "true"}] }
    if {$pair eq "r1-r2"} { set up12 [expr {$in eq "true"}] }
    if {$pair eq "r0-r2" && $in eq "true"} { fail "r0 and r2 were in range of each other" }
    lappend path $t [expr {$up01 && $up12}]
}
set breaks {}; set heals {}; set prev 0
foreach {t up} $path {
    if {$prev && !$up} { lappend breaks $t }
    if {!$prev && $up && $t > 2.0} { lappend heals $t }
    set prev $up
}
if {[llength $breaks] != 1 || [llength $heals] != 1} { fail "expected one break and one heal of the path, got breaks {$breaks} heals {$heals}" }
set tb [lindex $breaks 0]; set th [lindex $heals 0]
puts "rig: path 0-1-2 broke at [format %.2f $tb] s and healed at [format %.2f $th] s (relay's tracked position)"
proc up_at {path t} { set u 0; foreach {pt up} $path { if {$pt <= $t} { set u $up } }; return $u }
# AODV buffers packets while it has no route and delivers them once the
# route is back: "delivered" here is on time, within 1 s of being sent (uid
# matched), which is what the channel decides.
set sent {}; set recv {}; set drops 0; set on_time 0
set f [open $work/out/trace.tr]
while {[gets $f line] >= 0} {
    set w [split [regsub -all { +} $line " "] " "]
    if {[lindex $w 3] eq "AGT" && [lindex $w 6] eq "cbr"} {
        set uid [lindex $w 5]
        if {[lindex $w 0] eq "s" && [lindex $w 2] eq "_0_"} { lappend sent [lindex $w 1]; set sent_at($uid) [lindex $w 1] }
        if {[lindex $w 0] eq "r" && [lindex $w 2] eq "_2_"} {
            lappend recv [lindex $w 1]
            if {[info exists sent_at($uid)] && [lindex $w 1] - $sent_at($uid) < 1.0} { incr on_time }
        }
    }
    if {[lindex $w 3] eq "RAD" && [lindex $w 0] eq "D" && [lindex $w 4] eq "RET"} { incr drops }
}
close $f
set implied 0
foreach t $sent { if {[up_at $path $t]} { incr implied } }
set ratio [expr {double($on_time) / [llength $sent]}]
set implied_ratio [expr {double($implied) / [llength $sent]}]
puts "on-time delivery [format %.3f $ratio] ([llength $recv] of [llength $sent] delivered in all, AODV's buffer included), implied by the rig's channel [format %.3f $implied_ratio]"
puts "(tolerance 0.15: AODV's detection of the break and its route discovery once the relay is back, whose RREQ retries back off over ~3 s)"
puts "unicast frames the radio gave up on (RAD D RET, AODV's link-break signal): $drops"
if {abs($ratio - $implied_ratio) > 0.15} { fail "delivery ratio too far from what the channel implies" }
if {$drops == 0} { fail "no undelivered unicast frame reported to AODV" }
set before 0; set during 0; set after 0
foreach t $recv {
    if {$t < $tb} { incr before } elseif {$t > $tb + 1.0 && $t < $th} { incr during } elseif {$t >= $th && $t < $th + 5.0} { incr after }
}
set first_after ""
foreach t $recv { if {$t >= $th} { set first_after $t; break } }
puts "delivered: $before before the break, $during while broken (after 1 s), $after in the 5 s after the heal (first at $first_after)"
if {$before == 0} { fail "nothing delivered before the break" }
if {$during > 0} { fail "packets delivered while the relay was out of range" }
if {$after == 0} { fail "the route did not heal within 5 s of the relay coming back" }
# The clock: r2's daemon runs 5 s ahead; its offset is measured and its
# frames' lag is that of the rig, not 5 s.
set f [open $work/out/radio.jsonl]; set log [read $f]; close $f
set offset ""; set p95 ""
foreach line [split $log "\n"] {
    if {[string match {*"robot":"r2"*} $line] && [string match {*"type":"radio_counters"*} $line]} {
        regexp {"clock_offset_s":([-0-9.eE+]+)} $line -> offset
    }
    if {[string match {*"robot":"r2"*} $line] && [string match {*"type":"radio_lag"*} $line]} {
        regexp {"p95_ms":([-0-9.eE+]+)} $line -> p95
    }
}
if {$offset eq "" || abs($offset - 5.0) > 0.1} { fail "r2's clock offset measured as '$offset', not 5 s" }
if {$p95 eq "" || $p95 > 500} { fail "r2's frame lag p95 '$p95' ms: arrival times not corrected" }
puts "r2: clock offset measured [format %.4f $offset] s (injected 5.0), frame lag p95 $p95 ms"
puts "relay: ok"
TCL
