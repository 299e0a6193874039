# One example's row for ./mint bench experiment, from its mint.jsonl.
# Arguments: LOG START END NAME ROWS: prints the row for the table and
# appends it to the file ROWS as one JSON object (the
# schema's fields: name, sim_s, wall_s, speedup, robots, moves, collisions,
# blocked, mean_final_err_in, fidelity_mean_m, fidelity_max_m; and poses,
# pose_source, arrived, failed).
source [file join [file dirname [info script]] .. .. scripts runlog.tcl]
lassign $argv log start end name rows
set wall [expr {$end - $start}]
set recs [runlog-records $log]
set sim 0.0; set poses 0; set source ""; set moves 0; set arrived 0; set failed 0; set blocked 0
set robots {}
set targets [dict create]
set errors {}
set fid_mean {}; set fid_max {}
foreach r $recs {
    set t [runlog-get $r t 0]
    if {$t > $sim} { set sim $t }
    switch -- [runlog-get $r type] {
        pose { incr poses; set source [runlog-get $r source] }
        attach { lappend robots [runlog-get $r robot] }
        request {
            incr moves
            # target_in is an array: read from the raw values kept below.
        }
        outcome {
            set reason [runlog-get $r reason]
            if {$reason eq "arrived"} { incr arrived } elseif {$reason eq "blocked"} { incr blocked } elseif {$reason ne "superseded"} { incr failed }
        }
        replay { if {[runlog-get $r kind] eq "refused"} { incr blocked } }
        fidelity { lappend fid_mean [runlog-get $r mean_m]; lappend fid_max [runlog-get $r max_m] }
    }
}
# Final error of an arrived move: its final pose against its target (inches;
# mint.jsonl's keys are in alphabetical order, arrays are read from the line).
set f [open $log]
while {[gets $f line] >= 0} {
    if {![regexp {"id":(\d+)} $line -> id]} continue
    if {[string match {*"type":"request"*} $line] && [regexp {"target_in":\[([-0-9.eE+]+),([-0-9.eE+]+)\]} $line -> x y]} {
        dict set targets $id [list $x $y]
    } elseif {[string match {*"type":"outcome"*} $line] && [string match {*"reason":"arrived"*} $line]
              && [dict exists $targets $id] && [regexp {"x_in":([-0-9.eE+]+)} $line -> x]
              && [regexp {"y_in":([-0-9.eE+]+)} $line -> y]} {
        lassign [dict get $targets $id] tx ty
        lappend errors [expr {hypot($x - $tx, $y - $ty)}]
    }
}
close $f
set radius [runlog-radius $log]
set collisions [llength [runlog-close-pairs $recs [expr {2 * $radius}]]]
proc mean {xs} { expr {[llength $xs] ? [tcl::mathop::+ 0.0 {*}$xs] / [llength $xs] : "null"} }
proc num {v} { expr {$v eq "null" ? "null" : [format %.4f $v]} }
set speedup [expr {$wall > 0 ? $sim / $wall : 0}]
set fid_max [expr {[llength $fid_max] ? [tcl::mathfunc::max {*}$fid_max] : "null"}]
set out [open $rows a]
puts $out [format {{"name":"%s","sim_s":%.3f,"wall_s":%.3f,"speedup":%.3f,"robots":%d,"moves":%d,"collisions":%d,"blocked":%d,"mean_final_err_in":%s,"fidelity_mean_m":%s,"fidelity_max_m":%s,"poses":%d,"pose_source":"%s","arrived":%d,"failed":%d}} \
    $name $sim $wall $speedup [llength [lsort -unique $robots]] $moves $collisions $blocked [num [mean $errors]] \
    [num [mean $fid_mean]] [num $fid_max] $poses $source $arrived $failed]
close $out
proc cell {x fmt} { expr {$x eq "null" ? "-" : [format $fmt $x]} }
puts [format "%-22s %8.1f %8.1f %8.2f %6d %6d %6d %7d %9s %9s %9s" $name $sim $wall $speedup \
    [llength [lsort -unique $robots]] $moves $collisions $blocked [cell [mean $errors] %.3f] \
    [cell [mean $fid_mean] %.2f] [cell $fid_max %.2f]]
