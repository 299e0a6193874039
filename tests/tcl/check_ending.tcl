# ending.sh's checks on mint.jsonl after a run ended mid-move:
#   tclsh check_ending.tcl REASON
# the stop sent naming REASON, r0's move ended by it, r0 standing
# afterwards, and an end record giving REASON.
set reason [lindex $argv 0]
set f [open mint.jsonl]
set lines [split [string trim [read $f]] "\n"]
close $f
set stop -1
set i 0
foreach line $lines {
    if {$stop < 0 && [string match {*"kind":"operator"*} $line] && [string match "*operator stop by $reason*" $line]} {
        set stop $i
    }
    incr i
}
if {$stop < 0} { puts "no operator stop by $reason"; exit 1 }
set ended 0
set after {}
foreach line [lrange $lines $stop end] {
    if {[string match {*"type":"outcome"*} $line] && [string match {*"robot":"r0"*} $line] &&
        [string match {*"reason":"operator stop"*} $line]} { set ended 1 }
    if {[string match {*"type":"pose"*} $line] && [string match {*"robot":"r0"*} $line]} {
        regexp {"x_in":([-0-9.e]+)} $line -> x
        regexp {"y_in":([-0-9.e]+)} $line -> y
        lappend after [list $x $y]
    }
}
if {!$ended} { puts "r0's move was not ended by the stop"; exit 1 }
if {[llength $after] < 2} { puts "[llength $after] poses of r0 after the stop: not seen standing"; exit 1 }
# The stop is not ramped, but the wheels take a cycle to stand: the last two
# poses after it at one place (the tracker's noise aside).
lassign [lindex $after end-1] x1 y1
lassign [lindex $after end] x2 y2
set moved [expr {hypot($x2 - $x1, $y2 - $y1)}]
if {$moved > 0.1} { puts "r0 still moving after the stop: $moved in between its last two poses"; exit 1 }
lassign [lindex $after 0] x0 y0
if {$x0 < 21} { puts "r0 at x $x0 in: it never moved"; exit 1 }
# The end record (the session's last lag summary may follow it) says why.
set end_record ""
foreach line [lrange $lines $stop end] {
    if {[string match {*"type":"end"*} $line]} { set end_record $line }
}
if {![string match "*\"reason\":\"$reason*" $end_record]} {
    puts "no end record after the stop giving the reason $reason: \"$end_record\""; exit 1
}
puts "stop by $reason at record $stop, r0 stood at $x2 $y2 ([llength $after] poses after)"
