# examples/crossing.tcl: both arrive, one paused for the other, the centres
# never closer than a diameter.
source [file join [file dirname [info script]] checklib.tcl]
set outcomes [of-type outcome]
expect {[llength $outcomes] == 2} "two outcomes: $outcomes"
foreach o $outcomes { expect {[runlog-get $o reason] eq "arrived"} "arrived: $o" }
# Yielding: a planned pause, or a step aside "to let robot rX pass".
set yields [lmap e [of-type event] {
    expr {[runlog-get $e kind] eq "pause" || [string match "*to let robot * pass*" [runlog-get $e detail]]
          ? [runlog-get $e robot] : [continue]}
}]
expect {[llength [lsort -unique $yields]] == 1} "exactly one robot yields (pauses or steps aside): $yields"
set pauses $yields
set close [runlog-close-pairs $recs 13.4]
expect {[llength $close] == 0} "no approach under a diameter: $close"
set closest 1e9
foreach e [runlog-close-pairs $recs 40] { set closest [expr {min($closest, [lindex $e 3])}] }
puts "check_crossing: ok, [lindex $pauses 0] yields, closest approach [format %.1f $closest] in"

# trace.nam: every line as nam reads it, and the nodes drawn where the
# robots were tracked (NAM shows the real motion).
source [file join [file dirname [info script]] namcheck.tcl]
set nam [nam-movements trace.nam]
expect {[dict exists $nam 0] && [dict exists $nam 1]} "movements of both nodes in trace.nam"
set compared 0
foreach p [of-type pose] {
    set node [runlog-get $p node]
    set t [runlog-get $p t]
    if {$node eq "" || int($t * 20) % 20 != 0} continue  ;# once a second
    set drawn [nam-position [dict get $nam $node] $t]
    if {$drawn eq ""} continue
    lassign $drawn x y
    set off [expr {hypot($x - [runlog-get $p x_m], $y - [runlog-get $p y_m])}]
    expect {$off < 8.0} "nam draws node $node at ($x, $y) at $t s, tracked at ([runlog-get $p x_m], [runlog-get $p y_m]): $off m off"
    incr compared
}
expect {$compared > 20} "nam positions compared: $compared"
puts "check_crossing: trace.nam reads as nam reads it; $compared positions match the tracked ones"
