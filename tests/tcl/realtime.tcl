# Real-time mode: with ns-2's RealTime scheduler the testbed runs on the wall
# clock (virtual robots paced by it); a move arrives at a plausible time and
# the simulation clock kept up with the wall clock.
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 2
$ns use-scheduler RealTime
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1
set wall0 [clock milliseconds]
proc arrived {id result x y} {
    global ns wall0
    set sim [$ns now]
    set wall [expr {([clock milliseconds] - $wall0) / 1000.0}]
    check {$result eq "arrived" && hypot($x - 300, $y - 160) < 8} "arrival: $result at $x $y"
    # 17.5 in at 190 mm/s with ramps: about 3 s after the request at 0.5 s.
    check {$sim > 2.5 && $sim < 6.0} "arrived at simulation time $sim"
    check {abs($wall - $sim) < 1.0} "real time: wall clock $wall s vs simulation $sim s"
    puts "realtime: ok (arrived at $sim s, wall clock $wall s)"
    exit 0
}
$node_(0) mint-on-arrival arrived
$ns at 0.5 "$node_(0) mint-move 300 160 60"
$ns at 20 {puts stderr "FAIL: no arrival"; exit 1}
$ns run
