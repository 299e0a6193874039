# examples/obstacle-detour.tcl: arrives around the box, the path never
# overlaps it, the detour's excess over the straight line is printed.
source [file join [file dirname [info script]] checklib.tcl]
foreach o [of-type outcome] { expect {[runlog-get $o reason] eq "arrived"} "arrived: $o" }
expect {[llength [of-type outcome]] == 2} "two moves"
# The box (62..82 x 50..66 in) grown by the robot's radius, 6.7 in.
foreach p [of-type pose] {
    set x [runlog-get $p x_in]; set y [runlog-get $p y_in]
    expect {!($x > 62 - 6.7 && $x < 82 + 6.7 && $y > 50 - 6.7 && $y < 66 + 6.7)} "robot overlaps the box at ($x, $y) in"
}
expect {[regexp {detour: ([0-9.]+) in travelled, ([0-9.]+) in straight, excess ([0-9.]+) %} [log-text] -> path straight excess]} \
    "the detour is printed"
# Straight across is 64 in; around the box's inflated corners it is longer.
expect {$excess > 2 && $excess < 60} "detour excess $excess %"
puts "check_obstacle_detour: ok, $path in travelled for $straight in straight ($excess % excess)"
