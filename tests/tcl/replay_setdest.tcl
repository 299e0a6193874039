# A scenario file written by ns-2's own setdest (tests/tcl/replay_setdest.sh
# generates it) replayed with -fit on the kinematic twin: fitted onto the
# reachable arena, staged at the file's initial positions, replayed to the
# end with every move arrived, blocked or superseded (none failed, none
# killing the run), fidelity figures per node; nodes beyond the robots stay
# on ns-2's setdest.
#   env MINT_SCENARIO (file), MINT_TESTBED (testbed-replay.yaml cut to
#   MINT_ROBOTS robots), MINT_ROBOTS (nodes that ride robots),
#   MINT_DURATION (setdest's -t)
source [file join [file dirname [info script]] testlib.tcl]
set here [file dirname [info script]]
set file $env(MINT_SCENARIO)
set robots $env(MINT_ROBOTS)
set duration $env(MINT_DURATION)

# What the file says, read independently of mint-replay.
set f [open $file r]
set text [read $f]
close $f
regexp {nodes: (\d+),.*max x: ([0-9.]+), max y: ([0-9.]+)} $text -> nn maxx maxy
set legs 0
foreach {all i} [regexp -all -inline {\$ns_ at [0-9.]+ "\$node_\((\d+)\) setdest} $text] {
    if {$i < $robots} { incr legs }
}
foreach {all i axis v} [regexp -all -inline {\$node_\((\d+)\) set ([XY])_ ([0-9.]+)} $text] { set initial($i,$axis) $v }

wireless-scenario $nn
mint-testbed $env(MINT_TESTBED)
for {set i 0} {$i < $robots} {incr i} { $node_($i) mint-attach r$i }
set scheduled [mint-replay $file -fit]
check {$scheduled == $legs} "every robot leg is scheduled: $scheduled of $legs"

proc finish {} {
    global ns node_ nn robots maxx maxy initial
    puts [mint-fidelity]
    set fit [lindex [jsonl-records fit] 0]
    set s [dict get $fit sim_m_per_arena_in]
    check {abs($s - max($maxx / 128.6, $maxy / 104.6)) < 1e-6} "fitted scale from the header's field: $s"
    check {[llength [jsonl-records testbed]] == 1} "one testbed header, the fitted one"
    set staging [lindex [jsonl-records staging] 0]
    check {[dict get $staging mode] eq "place" && [dict get $staging duration_s] == 0} "staged by placing: $staging"
    # Staged robots start at (or, kept apart, near) the file's initial positions.
    set attach [jsonl-records attach]
    check {[llength $attach] == $robots} "each robot attached once: [llength $attach]"
    foreach a $attach {
        set i [dict get $a node]
        set off [expr {hypot([dict get $a x_m] - $initial($i,X), [dict get $a y_m] - $initial($i,Y))}]
        check {$off < 25 * $s} "node $i staged within 25 in of its initial position: $off m"
    }
    set reasons {}
    foreach o [jsonl-records outcome] { lappend reasons [dict get $o reason] }
    foreach r $reasons { check {$r in {arrived blocked superseded}} "no move failed: $reasons" }
    check {[llength [lsearch -all $reasons arrived]] > 0} "moves arrived: [llength $reasons] outcomes"
    # A leg's speed is never below the robot's minimum (20 mm/s).
    foreach r [jsonl-records request] { check {[dict get $r speed_mm_s] >= 20 - 1e-6} "request at >= 20 mm/s: $r" }
    set fid [jsonl-records fidelity]
    check {[llength $fid] == $robots} "one fidelity record per riding node: [llength $fid]"
    foreach r $fid {
        check {[dict get $r mean_m] >= 0 && [dict get $r max_m] >= [dict get $r mean_m]} "fidelity figures: $r"
        check {[dict get $r observed_s] > 0} "fidelity covers the run: $r"
    }
    # Nodes without a robot moved by ns-2's setdest, as the file says.
    for {set i $robots} {$i < $nn} {incr i} {
        $node_($i) log-movement
        set moved [expr {hypot([$node_($i) set X_] - $initial($i,X), [$node_($i) set Y_] - $initial($i,Y))}]
        check {$moved > 1} "node $i (no robot) moved on ns-2's setdest: $moved m"
    }
    puts "replay_setdest: ok"
    exit 0
}
# setdest's last leg starts before $duration; the longest (the field's
# diagonal, 1480 m) at the robots' minimum speed (20 mm/s, 7.2 sim m/s here)
# takes 207 s. Checked after all of them could have ended, arrivals are
# certain whatever scenario setdest drew (at $duration + 30 some draws had
# none yet: every leg long and slow).
$ns at [expr {$duration + 240}] finish
$ns run
