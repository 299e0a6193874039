# Reading a run's mint.jsonl from tclsh (./mint check's report, ./mint bench
# experiment's summary): records as flat dicts, and close approaches between
# robots.

# Every record of the file as a dict of its flat fields (arrays are left out).
proc runlog-records {path} {
    set f [open $path]
    set out {}
    while {[gets $f line] >= 0} {
        set rec {}
        foreach {all key value} [regexp -all -inline {"([a-z_]+)":("(?:[^"\\]|\\.)*"|-?[0-9.eE+-]+|true|false)} $line] {
            if {![dict exists $rec $key]} { dict set rec $key [string map {\\" \"} [string trim $value \"]] }
        }
        lappend out $rec
    }
    close $f
    return $out
}

proc runlog-get {rec key {default ""}} { expr {[dict exists $rec $key] ? [dict get $rec $key] : $default} }

# Episodes of two robots' centres closer than limit_in, from the pose
# records (each robot held at its last pose): {t robot_a robot_b distance_in}
# at the start of each episode, its closest distance.
proc runlog-close-pairs {recs limit_in} {
    set poses {}
    foreach r $recs {
        if {[runlog-get $r type] eq "pose"} {
            lappend poses [list [runlog-get $r t] [runlog-get $r robot] [runlog-get $r x_in] [runlog-get $r y_in]]
        }
    }
    array set at {}
    array set open {}
    set episodes {}
    foreach p [lsort -real -index 0 $poses] {
        lassign $p t robot x y
        set at($robot) [list $x $y]
        foreach other [array names at] {
            if {$other eq $robot} continue
            lassign $at($other) ox oy
            set d [expr {hypot($x - $ox, $y - $oy)}]
            set pair [lsort [list $robot $other]]
            if {$d < $limit_in} {
                if {![info exists open($pair)]} {
                    set open($pair) [llength $episodes]
                    lappend episodes [list $t {*}$pair $d]
                } elseif {$d < [lindex $episodes $open($pair) 3]} {
                    lset episodes $open($pair) 3 $d
                }
            } else {
                unset -nocomplain open($pair)
            }
        }
    }
    return $episodes
}

# The robots' largest radius (inches) in the file's testbed header.
proc runlog-radius {path} {
    set f [open $path]
    gets $f header
    close $f
    set r 0.0
    foreach {all v} [regexp -all -inline {"radius_in":([0-9.eE+-]+)} $header] { set r [expr {max($r, $v)}] }
    return [expr {$r > 0 ? $r : 6.7}]
}
