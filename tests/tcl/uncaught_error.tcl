# An uncaught bad argument ends ns with a non-zero exit status and the message.
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 1
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
$node_(0) mint-move 400 400 fast
puts "unreachable"
exit 0
