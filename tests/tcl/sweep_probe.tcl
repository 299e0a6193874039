# A small experiment for the sweep test (tests/tcl/sweep.sh): robot r0 drives
# 40 in at the speed the sweep gives it (mint-param), and reports figures of
# its own (mint-report): the arrival time and the simulated seconds asked for.
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 1
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
set speed [mint-param speed 40.0]
check {[string is double -strict $speed]} "speed is a number: $speed"
check-error {mint-param 1bad 0} {mint-param: name "1bad" must be*}
check-error {mint-report "" 1} {mint-report: name "" must be*}
proc arrived {id result x y} {
    global ns
    mint-report arrival_s [$ns now]
    mint-report result $result
}
$node_(0) mint-on-arrival arrived
$ns at 0.5 "$node_(0) mint-move 480 160 $speed"
$ns at 12.0 "mint-report rng_draw [ns-random]; exit 0"
$ns run
