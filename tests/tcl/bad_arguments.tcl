# Every bad argument to the mint-* commands is a Tcl error naming it and why.
source [file join [file dirname [info script]] testlib.tcl]
set here [file dirname [info script]]

# Before any testbed is loaded.
wireless-scenario 3
check-error {$node_(0) mint-move 100 100} {mint-move: no testbed loaded: call "mint-testbed FILE" first}

# Testbed files: missing, malformed (with file and line), wrong arity.
check-error {mint-testbed /nonexistent/testbed.yaml} {mint-testbed: testbed file /nonexistent/testbed.yaml does not exist}
set bad [open bad.yaml w]
puts $bad "arena: {width_in: 144, height_in: 120}\nrobots:\n  - {id: r0, start: \[20, 20, 0\], tag_in: big}"
close $bad
check-error {mint-testbed bad.yaml} {mint-testbed: */bad.yaml:3: robot r0 tag_in must be a number, not 'big'}
set bad [open bad2.yaml w]
puts $bad "arena: {width_in: 144\nrobots: \[\n"
close $bad
check-error {mint-testbed bad2.yaml} {mint-testbed: */bad2.yaml:*: malformed YAML*}
check-error {mint-testbed} {mint-testbed: wrong # args*}

# Which scheduler a testbed file needs: real cameras only see the present.
check {[mint-testbed-needs-real-time [file join $here testbed-test.yaml]] == 0} "a virtual testbed runs in virtual time"
check {[mint-testbed-needs-real-time [file join $here ../../examples/testbed-hardware.yaml]] == 1} \
    "the hardware example needs real time"
check-error {mint-testbed-needs-real-time /nonexistent/testbed.yaml} {mint-testbed: testbed file /nonexistent/testbed.yaml does not exist}
check-error {mint-testbed-needs-real-time} {mint-testbed-needs-real-time: wrong # args*}

mint-testbed [file join $here testbed-test.yaml]
check-error {mint-testbed [file join $here testbed-test.yaml]} {mint-testbed: a testbed is already loaded}

# Attaching.
check-error {$node_(0) mint-attach r9} {mint-attach: unknown robot "r9": the testbed * has r0, r1}
check-error {$node_(0) mint-attach} {mint-attach: wrong # args*}
$node_(0) mint-attach r0
check-error {$node_(1) mint-attach r0} {mint-attach: robot r0 already carries node 0}
check-error {$node_(2) mint-move 400 400} {mint-move: node 2 has no robot: call "$node mint-attach ROBOT" first}
check-error {$node_(2) mint-position} {mint-position: node 2 has no robot*}
check-error {$node_(2) mint-on-arrival {puts hi}} {mint-on-arrival: node 2 has no robot*}

# mint-move's values.
check-error {$node_(0) mint-move abc 100} {mint-move: x must be a number, not "abc"}
check-error {$node_(0) mint-move 100 12x} {mint-move: y must be a number, not "12x"}
check-error {$node_(0) mint-move nan 100} {mint-move: x must be a finite number, not "nan"}
check-error {$node_(0) mint-move 100 inf} {mint-move: y must be a finite number, not "inf"}
check-error {$node_(0) mint-move 2000 400} {mint-move: x 2000 is outside the arena: robot r0 can reach x in \[53.6, 1098.4\] m}
check-error {$node_(0) mint-move 400 -5} {mint-move: y -5 is outside the arena*}
check-error {$node_(0) mint-move 576 480} {mint-move: destination (576, 480) is inside obstacle 0 of the testbed}
check-error {$node_(0) mint-move 400 400 -1} {mint-move: speed must be positive, not -1}
check-error {$node_(0) mint-move 400 400 0} {mint-move: speed must be positive, not 0}
check-error {$node_(0) mint-move 400 400 200} {mint-move: speed 200 m/s exceeds robot r0's limit of 157.48 m/s (500 mm/s on the arena)}
check-error {$node_(0) mint-move 400 400 2} {mint-move: speed 2 m/s is below the slowest a Roomba drives, 6.29921 m/s (20 mm/s on the arena): the move would never end}
check-error {$node_(0) mint-move 400} {mint-move: wrong # args: should be "mint-move x y ?speed? ?-strict?"}
check-error {$node_(0) mint-move 400 400 10 10} {mint-move: wrong # args*}

# A node that is not a MobileNode (a wired node).
set wired [new Node]
check-error {$wired mint-attach r1} {mint-attach: node _o* is not a MobileNode*}

# Nothing was lost: a valid move after all the rejected ones still works.
set id [$node_(0) mint-move 400 400 100]
check {$id == 1} "first accepted request has id 1, got $id"
puts "bad_arguments: ok"
exit 0
