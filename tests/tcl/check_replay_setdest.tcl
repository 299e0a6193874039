# examples/replay-setdest.tcl: 12 nodes on 12 robots, fitted, staged, to the
# end with every move arrived, blocked or superseded, fidelity printed.
source [file join [file dirname [info script]] checklib.tcl]
expect {[llength [of-type fit]] == 1} "one fit record"
expect {[llength [of-type attach]] == 12} "twelve robots attached"
expect {[runlog-get [lindex [of-type staging] 0] mode] eq "place"} "staged by placing"
# The real closed loop: drivers, virtual Roombas, controller and planner,
# poses from the tracker's error model.
expect {[runlog-get [lindex [of-type testbed] 0] pose_source] eq "model"} "the testbed runs pose_source: model"
expect {[llength [of-type pose]] > 0 && [lsearch -exact [lmap p [of-type pose] { runlog-get $p source }] ground-truth] < 0} \
    "every pose from the error model"
set reasons [lmap o [of-type outcome] { runlog-get $o reason }]
expect {[llength $reasons] > 12} "moves ended: [llength $reasons]"
foreach r $reasons { expect {$r in {arrived blocked superseded}} "no failed move: $reasons" }
# Every move has its outcome: those under way when the experiment ended are
# ended by it (blocked or late), not left open.
set ended [lmap o [of-type outcome] { runlog-get $o id }]
foreach q [of-type request] {
    expect {[runlog-get $q id] in $ended} "move [runlog-get $q id] has no outcome"
}
expect {[llength [lmap o [of-type outcome] { expr {[runlog-get $o ended_by ""] ne "" ? $o : [continue]} }]] > 0} \
    "moves under way at the end are ended by it"
expect {[llength [of-type fidelity]] == 12} "fidelity for every node"
expect {[string match "*fidelity of the replay*" [log-text]]} "the fidelity summary is printed"
set t_end 0
foreach r $recs { set t_end [expr {max($t_end, [runlog-get $r t 0])}] }
expect {$t_end >= 129} "ran to the end: $t_end s"
puts "check_replay_setdest: ok, [llength $reasons] outcomes"
