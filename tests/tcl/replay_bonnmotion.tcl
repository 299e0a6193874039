# A BonnMotion scenario (written to its documented formats: the native
# .movements with its .params, or the ns-2 export's .ns_movements with its
# .ns_params; BonnMotion is not in Debian) replayed with -fit: the field
# comes from the parameter file, every leg is driven to its waypoint.
#   env MINT_BM_FILE: the movement file
source [file join [file dirname [info script]] testlib.tcl]
set here [file dirname [info script]]
wireless-scenario 3
mint-testbed [file join $here testbed-replay-3.yaml]
for {set i 0} {$i < 3} {incr i} { $node_($i) mint-attach r$i }
check {[mint-replay [file join $here $env(MINT_BM_FILE)] -fit] == 5} "five legs"
lassign [$node_(1) mint-position] x y
check {hypot($x - 460, $y - 360) < 1e-6} "node 1 staged at its first waypoint: $x $y"
$ns at 60 {
    set fit [lindex [jsonl-records fit] 0]
    # The .params field is 500 x 400 m: x is the tighter axis (128.6 in reachable).
    check {abs([dict get $fit sim_m_per_arena_in] - 500 / 128.6) < 1e-9} "fitted to the params' field: $fit"
    foreach o [jsonl-records outcome] { check {[dict get $o reason] eq "arrived"} "every leg arrived: $o" }
    foreach i {0 1 2} want {{450 370} {60 380} {250 20}} {
        lassign [$node_($i) mint-position] x y
        check {hypot($x - [lindex $want 0], $y - [lindex $want 1]) < 4} "node $i at its last waypoint $want: $x $y"
    }
    puts [mint-fidelity]
    puts "replay_bonnmotion: ok"
    exit 0
}
$ns run
