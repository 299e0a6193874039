# Summary of one experiment's mint.jsonl for ./mint bench experiment.
# Arguments: LOG START END NAME JSON
lassign $argv log start end name json
set wall [expr {$end - $start}]
set f [open $log r]
set sim 0; set poses 0; set arrived 0; set failed 0; set source ""
while {[gets $f line] >= 0} {
    regexp {"t":([-0-9.eE+]+)} $line -> t
    if {$t > $sim} { set sim $t }
    if {[string match {*"type":"pose"*} $line]} {
        incr poses
        regexp {"source":"([^"]+)"} $line -> source
    }
    if {[string match {*"type":"outcome"*} $line]} {
        if {[string match {*"arrived":true*} $line]} { incr arrived } else { incr failed }
    }
}
close $f
set speedup [expr {$sim / $wall}]
puts [format "%-28s %10s" "experiment" $name]
puts [format "%-28s %10.1f" "simulated time (s)" $sim]
puts [format "%-28s %10.1f" "wall time (s, incl. set-up)" $wall]
puts [format "%-28s %10.2f" "faster than real time (x)" $speedup]
puts [format "%-28s %10.1f" "tracked poses per wall s" [expr {$poses / $wall}]]
puts [format "%-28s %10s" "pose source" $source]
puts [format "%-28s %7d/%d" "moves arrived" $arrived [expr {$arrived + $failed}]]
if {$json ne ""} {
    set out [open $json w]
    puts $out [format {{"experiment":"%s","sim_s":%.3f,"wall_s":%.3f,"speedup":%.3f,"poses":%d,"poses_per_wall_s":%.1f,"pose_source":"%s","arrived":%d,"failed":%d}} \
        $name $sim $wall $speedup $poses [expr {$poses / $wall}] $source $arrived $failed]
    close $out
}
