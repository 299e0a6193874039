# A fitted replay whose waypoint lands inside an obstacle: the fit maps the
# file's field onto the arena, not around its obstacles, so a waypoint may
# fall in one. That never kills the run: the robot drives to the nearest
# point it can stand on, the terminal and a "replay" record (kind
# target_moved) say so, and the fidelity still measures against the file's
# waypoint. Without -fit the same waypoint stays the error it is.
source [file join [file dirname [info script]] testlib.tcl]
set here [file dirname [info script]]
wireless-scenario 1
mint-testbed [file join $here testbed-replay-obstacle.yaml]
$node_(0) mint-attach r0

# A 1000 m square field: fitted, its centre (500, 500) is the arena's centre,
# (72, 60) in, the middle of the box [60, 84] x [50, 70] in.
set f [open box.setdest w]
puts $f "#\n# nodes: 1, pause: 2.00, max speed: 20.00, max x: 1000.00, max y: 1000.00\n#"
puts $f "\$node_(0) set X_ 100.0\n\$node_(0) set Y_ 500.0\n\$node_(0) set Z_ 0.0"
puts $f "\$ns_ at 1.0 \"\$node_(0) setdest 500.0 500.0 20.0\""
puts $f "\$ns_ at 45.0 \"\$node_(0) setdest 500.0 500.0 0.0\""
puts $f "\$ns_ at 47.0 \"\$node_(0) setdest 150.0 450.0 20.0\""
close $f

# Unfitted (8 m per inch: (500, 500) m is (62.5, 62.5) in, in the box too): an error.
check-error {mint-replay box.setdest} {mint-replay: box.setdest:7: mint-move: destination (500.0, 500.0) is inside obstacle 0*}
check {[mint-replay box.setdest -fit] == 3} "three legs from the file"

set results {}
proc done {args} { global results ns; lappend results [list [$ns now] {*}$args] }
$node_(0) mint-on-arrival done
$ns at 80 {
    set moved [lsearch -all -inline -regexp [jsonl-records replay] {kind target_moved}]
    check {[llength $moved] == 1} "one waypoint moved: $moved"
    set m [lindex $moved 0]
    check {[dict get $m node] == 0 && [dict get $m where] eq "box.setdest:7"} "the record names the node and the line: $m"
    check {[dict get $m moved_m] > 100 && [dict get $m moved_m] < 250} "moved out of the box, not far: [dict get $m moved_m] m"
    check {[string match "*inside obstacle 0*" [dict get $m detail]]} "the record says why: [dict get $m detail]"
    # The request went to the moved point, clear of the box by at least a radius.
    set req [lindex [jsonl-records request] 0]
    set f [open mint.jsonl]; set text [read $f]; close $f
    regexp {"target_in":\[([-0-9.eE+]+),([-0-9.eE+]+)\],"target_m"} $text -> tx ty
    set gap [expr {max(max(60 - $tx, $tx - 84), max(50 - $ty, $ty - 70))}]
    check {$gap >= 6.7} "the robot's target ($tx, $ty) in is clear of the box: $gap in"
    check {[llength $results] >= 1} "the first move ended: $results"
    lassign [lindex $results 0] t id result x y
    check {$result eq "arrived"} "the robot arrived at the nearest reachable point: $result ($x, $y)"
    # The intended trajectory is the file's: at 40 s it is (500, 500), the robot is not.
    puts [mint-fidelity]
    set fid [lindex [jsonl-records fidelity] 0]
    check {[dict get $fid max_m] > 100} "the fidelity measures against the file's waypoint: max [dict get $fid max_m] m"
    puts "replay_obstacle: ok"
    exit 0
}
$ns run
