# Real-time mode: with ns-2's RealTime scheduler the testbed runs on the wall
# clock (virtual robots paced by it); a move arrives at a plausible time and
# the simulation clock kept up with the wall clock; every pose's lag from
# capture to the simulation is measured and logged.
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
    # Every tracked pose carries its capture -> simulation lag.
    set f [open [mint-output mint.jsonl]]
    set lags {}
    foreach line [split [read $f] "\n"] {
        if {[string match {*"type":"pose"*} $line] && [regexp {"lag_ms":([0-9.eE+-]+)} $line -> lag]} {
            lappend lags $lag
        }
    }
    close $f
    check {[llength $lags] >= 40} "poses with a measured lag: [llength $lags]"
    foreach lag $lags { check {$lag > 0 && $lag < 1000} "lag $lag ms" }
    puts "realtime: ok (arrived at $sim s, wall clock $wall s, [llength $lags] lags measured)"
    exit 0
}
$node_(0) mint-on-arrival arrived
$ns at 0.5 "$node_(0) mint-move 300 160 60"
$ns at 20 {puts stderr "FAIL: no arrival"; exit 1}
$ns run
