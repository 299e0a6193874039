# A node moved by mint-move ends within tolerance of its target at a plausible
# time; its X_/Y_, mint-position, the trace's M lines and mint.jsonl agree.
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 2
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1

# Where the cameras see the robots (within 0.1 in = 0.8 m, 1 degree).
check {hypot([$node_(0) set X_] - 160.0, [$node_(0) set Y_] - 160.0) < 0.8} "attach places node 0 at r0's start (160, 160) m: [$node_(0) set X_] [$node_(0) set Y_]"
check {abs(abs([lindex [$node_(1) mint-position] 2]) - 180.0) < 1.0} "r1's heading: [$node_(1) mint-position]"

set arrivals {}
proc arrived {args} { global arrivals ns; lappend arrivals [concat [$ns now] $args] }
$node_(0) mint-on-arrival arrived

# 60 in (480 m) along +x at 40 m/s (127 mm/s): 12 s of driving, no turn.
$ns at 2.0 {set id [$node_(0) mint-move 640 160 40]}

proc finish {} {
    global ns node_ arrivals id
    check {[llength $arrivals] == 1} "one arrival callback, got: $arrivals"
    lassign [lindex $arrivals 0] t rid result x y
    check {$rid == $id && $result eq "arrived"} "callback arguments: $arrivals"
    # 12 s at cruise speed plus the driver's ramps (150 mm/s^2 up, 250 down),
    # and possibly a camera-guided final correction.
    check {$t >= 14.0 && $t <= 18.5} "arrives about 12.7 s after 2.0 s, at $t"
    check {hypot($x - 640, $y - 160) < 8.0} "within 1 in (8 m) of the target: ($x, $y)"
    lassign [$node_(0) mint-position] px py heading
    check {hypot($px - 640, $py - 160) < 8.0} "mint-position near the target: $px $py"
    check {abs([$node_(0) set X_] - $px) < 1e-6} "X_ is the tracked position"

    # The trace: M lines every cycle while moving, at the times the robot was there.
    set moves [trace-moves 0]
    check {[llength $moves] > 200} "M lines for node 0 while it moves ([llength $moves])"
    foreach m $moves {
        lassign $m mt mx my
        # Cruise at 40 m/s after a 0.85 s ramp (which loses 17 m); a real
        # Roomba's wheels run up to 10 % slow under load on long moves.
        if {$mt > 3.0 && $mt < 14.0} {
            set expected [expr {160 + 40 * ($mt - 2.0) - 17}]
            check {abs($mx - $expected) < 8.0 + 0.1 * ($expected - 160)} "M line at $mt: x $mx, expected about $expected"
        }
    }
    lassign [lindex $moves end] lt lx ly
    check {hypot($lx - 640, $ly - 160) < 8.0} "last M line at the target: $lx $ly"

    # mint.jsonl: the request, poses labelled with their source, the outcome.
    set requests [jsonl-records request]
    check {[llength $requests] == 1 && [dict get [lindex $requests 0] robot] eq "r0"} "one request record"
    set poses [jsonl-records pose]
    check {[llength $poses] > 200} "pose records ([llength $poses])"
    set source [dict get [lindex $poses end] source]
    check {$source in {ground-truth sift}} "pose source is labelled: $source"
    set outcomes [jsonl-records outcome]
    check {[llength $outcomes] == 1 && [dict get [lindex $outcomes 0] arrived] eq "true"} "outcome record"
    puts "move_arrives: ok (arrived at $t s, source $source)"
    exit 0
}
$ns at 20.0 finish
$ns run
