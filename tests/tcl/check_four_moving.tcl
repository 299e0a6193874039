# examples/four-moving.tcl: four moves at once arrive, each robot tracked on
# a camera seam, no two robots closer than a diameter.
source [file join [file dirname [info script]] checklib.tcl]
set outcomes [of-type outcome]
expect {[llength $outcomes] == 4} "four outcomes: $outcomes"
foreach o $outcomes { expect {[runlog-get $o reason] eq "arrived"} "arrived: $o" }
foreach robot {r0 r1 r2 r3} {
    set seam 0
    foreach p [of-type pose] {
        if {[runlog-get $p robot] eq $robot && [runlog-get $p source] eq "sift" && [runlog-get $p cameras 0] >= 2} { incr seam }
    }
    expect {$seam > 0} "$robot was tracked by two cameras at once"
}
expect {[llength [runlog-close-pairs $recs 13.4]] == 0} "no approach under a diameter"
puts "check_four_moving: ok"
