# For tests/tcl/mint_check.sh: an experiment whose second move would fail
# (its destination is inside the testbed's obstacle).
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 1
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
$ns at 1.0 "$node_(0) mint-move 300 160 40"
$ns at 10.0 "$node_(0) mint-move 576 480 40"
$ns at 30.0 "exit 0"
$ns run
