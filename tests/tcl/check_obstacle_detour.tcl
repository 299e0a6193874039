# examples/obstacle-detour.tcl: arrives around the box, the path never
# overlaps it, the detour's excess over the straight line is printed.
source [file join [file dirname [info script]] checklib.tcl]
foreach o [of-type outcome] { expect {[runlog-get $o reason] eq "arrived"} "arrived: $o" }
expect {[llength [of-type outcome]] == 2} "two moves"
# The robot's centre never within its radius (6.7 in) of the box (62..82 x 50..66 in).
set clearance 1e9
foreach p [of-type pose] {
    set x [runlog-get $p x_in]; set y [runlog-get $p y_in]
    set dx [expr {max(62 - $x, 0, $x - 82)}]; set dy [expr {max(50 - $y, 0, $y - 66)}]
    set d [expr {hypot($dx, $dy)}]
    expect {$d >= 6.7} "robot overlaps the box at ($x, $y) in: centre $d in from it"
    set clearance [expr {min($clearance, $d)}]
}
expect {[regexp {detour: ([0-9.]+) in travelled, ([0-9.]+) in straight, excess ([0-9.]+) %} [log-text] -> path straight excess]} \
    "the detour is printed"
# Straight across is 64 in; around the box's inflated corners it is longer.
expect {$excess > 2 && $excess < 60} "detour excess $excess %"
puts "check_obstacle_detour: ok, $path in travelled for $straight in straight ($excess % excess), closest [format %.2f $clearance] in from the box"
