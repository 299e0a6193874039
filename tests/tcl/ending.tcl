# Ending an experiment mid-move (driven by ending.sh, which sends the
# signals): robot r0 starts a long move at 0.5 s; "moving" is printed once it
# is under way. MINT_ENDING says how the run ends:
#   signal  it waits (the shell sends SIGINT / SIGTERM)
#   exit    the script calls exit 0 mid-move
#   error   an event raises an uncaught Tcl error mid-move
# MINT_ENDING_TIME=real-time puts it on ns-2's RealTime scheduler.
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 2
if {[info exists env(MINT_ENDING_TIME)] && $env(MINT_ENDING_TIME) eq "real-time"} {
    $ns use-scheduler RealTime
}
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1
proc said {text} { puts $text; flush stdout }
# 92 in along +x at 20 m/s (2.5 in/s, 64 mm/s at the test scale of 8 m per in): ~37 s.
$ns at 0.5 "$node_(0) mint-move 900 160 20"
$ns at 1.5 {said "moving"}
switch -- $env(MINT_ENDING) {
    exit   { $ns at 2.0 {exit 0} }
    error  { $ns at 2.0 {no-such-command-mid-move} }
    signal {}
    default { error "MINT_ENDING: unknown \"$env(MINT_ENDING)\"" }
}
# Traffic-free ns events keep the simulation alive past the move.
for {set t 1} {$t < 200} {incr t} { $ns at $t {} }
$ns at 200 {puts stderr "FAIL: nothing ended the run"; exit 3}
$ns run
