# The scaling rows of ./mint bench experiment.
#   scaling-row.tcl LOG START END MOVING_ROBOTS CYCLE_S ROWS ?POSE_SOURCE?
#       one row from a scaling.tcl run's mint.jsonl: a table line on stdout,
#       the row as JSON appended to the file ROWS (one per line)
#   scaling-row.tcl --merge JSON ROWS LOG
#       adds "scaling" (the rows) and "scaling_conditions" (the virtual
#       testbed's "fidelity" event in LOG, and a hash of it) to JSON
# track_err_in / detect_rate: the virtual testbed's last "tracking" event
# (moving robots tracked vs the renderer's truth, since the start).
proc fidelity_of {log} {
    set f [open $log r]
    while {[gets $f line] >= 0} {
        if {[regexp {"kind":"fidelity","detail":"([^"]*)"} $line -> text] ||
            [regexp {"detail":"([^"]*)","kind":"fidelity"} $line -> text]} { close $f; return $text }
    }
    close $f
    error "scaling-row: $log has no fidelity event of the virtual testbed"
}
if {[lindex $argv 0] eq "--merge"} {
    lassign $argv - json rows log
    set text [fidelity_of $log]
    set hash [string range [lindex [exec sha256sum << $text] 0] 0 11]
    set f [open $rows r]; set lines [split [string trim [read $f]] "\n"]; close $f
    set f [open $json r]; set doc [string trim [read $f]]; close $f
    if {[string index $doc end] ne "\}"} { error "scaling-row: $json is not a JSON object" }
    set doc "[string range $doc 0 end-1],\"scaling\":\[[join $lines ,]\],\"scaling_conditions\":{\"text\":\"$text\",\"hash\":\"$hash\"}\}"
    set f [open $json w]; puts $f $doc; close $f
    puts "conditions (hash $hash): $text"
    exit 0
}
lassign $argv log start end moving cycle_s rows pose_source
if {$pose_source eq ""} { set pose_source sift }
set wall [expr {$end - $start}]
set f [open $log r]
set sim 0; set moves 0; set arrived 0; set failed 0; set blocked 0
set detected 0; set samples 0; set err_mean -1; set err_max -1
while {[gets $f line] >= 0} {
    if {![regexp {"t":([-0-9.eE+]+)} $line -> t]} { continue }
    if {$t > $sim} { set sim $t }
    if {[string match {*"type":"request"*} $line]} { incr moves }
    if {[string match {*"type":"outcome"*} $line]} {
        if {[string match {*"arrived":true*} $line]} { incr arrived } else { incr failed }
        if {[string match {*"reason":"blocked*} $line]} { incr blocked }
    }
    if {[string match {*"kind":"tracking"*} $line]} {
        regexp {(\d+) of (\d+) moving-robot cycles detected; tracked vs true ([0-9.]+) in mean, ([0-9.]+) in max} \
            $line -> detected samples err_mean err_max
    }
}
close $f
if {$samples == 0} { error "scaling-row: $log has no tracking event of the virtual testbed" }
set cycles [expr {round($sim / $cycle_s)}]
set speedup [expr {$sim / $wall}]
set ms [expr {1000.0 * $wall / $cycles}]
set rate [expr {double($detected) / $samples}]
puts [format "%-8d %-7s %9.1f %9.2f %9.2fx %9.2f %12.4f %12.4f %8.1f%%" $moving $pose_source $sim $wall $speedup $ms $err_mean $err_max \
    [expr {100 * $rate}]]
set f [open $rows a]
puts $f [format {{"name":"scaling-%s-%d","pose_source":"%s","sim_s":%.3f,"wall_s":%.3f,"speedup":%.3f,"robots":%d,"moves":%d,"arrived":%d,"failed":%d,"blocked":%d,"moving_robots":%d,"cycles":%d,"ms_per_cycle":%.3f,"track_err_in":%.4f,"track_err_max_in":%.4f,"detect_rate":%.4f}} \
    $pose_source $moving $pose_source $sim $wall $speedup $moving $moves $arrived $failed $blocked $moving $cycles $ms $err_mean $err_max $rate]
close $f
