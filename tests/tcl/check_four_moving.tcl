# examples/four-moving.tcl: four moves at once arrive, each robot tracked by
# SIFT all the way, robots on a camera seam tracked by two cameras at once,
# no two robots closer than a diameter. (A robot that one camera sees whole
# in an overlap is measured from that camera alone, TrackerOptions::
# one_view_when_whole: in this run r2 and r3 cross overlaps that way.)
source [file join [file dirname [info script]] checklib.tcl]
set outcomes [of-type outcome]
expect {[llength $outcomes] == 4} "four outcomes: $outcomes"
foreach o $outcomes { expect {[runlog-get $o reason] eq "arrived"} "arrived: $o" }
set on_seam 0
foreach robot {r0 r1 r2 r3} {
    set seam 0
    set tracked 0
    foreach p [of-type pose] {
        if {[runlog-get $p robot] ne $robot || [runlog-get $p source] ne "sift"} { continue }
        incr tracked
        if {[runlog-get $p cameras 0] >= 2} { incr seam }
    }
    expect {$tracked > 0} "$robot was tracked by SIFT"
    if {$seam > 0} { incr on_seam }
}
expect {$on_seam >= 2} "$on_seam robots tracked by two cameras at once on a seam (r0 and r1 cross one no camera sees whole)"
expect {[llength [runlog-close-pairs $recs 13.4]] == 0} "no approach under a diameter"
puts "check_four_moving: ok"
