# examples/replay-setdest.tcl: 12 nodes on 12 robots, fitted, staged, to the
# end with every move arrived, blocked or superseded, fidelity printed.
source [file join [file dirname [info script]] checklib.tcl]
expect {[llength [of-type fit]] == 1} "one fit record"
expect {[llength [of-type attach]] == 12} "twelve robots attached"
expect {[runlog-get [lindex [of-type staging] 0] mode] eq "place"} "staged by placing"
set reasons [lmap o [of-type outcome] { runlog-get $o reason }]
expect {[llength $reasons] > 12} "moves ended: [llength $reasons]"
foreach r $reasons { expect {$r in {arrived blocked superseded}} "no failed move: $reasons" }
expect {[llength [of-type fidelity]] == 12} "fidelity for every node"
expect {[string match "*fidelity of the replay*" [log-text]]} "the fidelity summary is printed"
set t_end 0
foreach r $recs { set t_end [expr {max($t_end, [runlog-get $r t 0])}] }
expect {$t_end >= 129} "ran to the end: $t_end s"
puts "check_replay_setdest: ok, [llength $reasons] outcomes"
