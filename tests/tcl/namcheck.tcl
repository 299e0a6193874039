# Reading trace.nam as nam 1.15 does (nam cannot run under Xvfb here): each
# line is an event letter and "-flag value" pairs; nam rejects a line whose
# event it does not know or whose time is not a number. Returns the node
# movements, {node {{t x y vx vy duration} ...}}, or fails naming the line.
proc nam-movements {path} {
    # Events nam's trace reader parses (nam's trace.cc / parser.cc).
    set known {n + - h r d l a A c v V W m f E D P G L R S T X y}
    set f [open $path]
    set moves [dict create]
    set lineno 0
    while {[gets $f line] >= 0} {
        incr lineno
        if {[string trim $line] eq ""} continue
        set event [string index $line 0]
        if {$event ni $known} { fail "trace.nam:$lineno: event '$event' is not one nam reads: $line" }
        set words [lrange [regexp -all -inline {\S+} $line] 1 end]
        set opts [dict create]
        for {set i 0} {$i < [llength $words]} {incr i} {
            set w [lindex $words $i]
            if {[string index $w 0] ne "-"} continue
            set v [lindex $words $i+1]
            if {$v ne "" && [string index $v 0] ne "-" || [string is double -strict $v]} { dict set opts $w $v; incr i } else { dict set opts $w "" }
        }
        if {![dict exists $opts -t]} { fail "trace.nam:$lineno: no -t time: $line" }
        set t [dict get $opts -t]
        if {$t ne "*" && ![string is double -strict $t]} { fail "trace.nam:$lineno: time '$t' is not a number: $line" }
        if {$event eq "n" && $t ne "*" && [dict exists $opts -x]} {
            foreach k {-s -x -y -U -V -T} {
                if {![dict exists $opts $k] || ![string is double -strict [dict get $opts $k]]} {
                    fail "trace.nam:$lineno: a node movement needs a number for $k: $line"
                }
            }
            dict lappend moves [dict get $opts -s] [list $t [dict get $opts -x] [dict get $opts -y] \
                [dict get $opts -U] [dict get $opts -V] [dict get $opts -T]]
        }
    }
    close $f
    return $moves
}

# Where nam draws the node at time t: its last movement line extrapolated
# by its velocity, for at most that line's duration.
proc nam-position {moves t} {
    set at {}
    foreach m $moves {
        if {[lindex $m 0] > $t} break
        set at $m
    }
    if {$at eq ""} { return {} }
    lassign $at t0 x y vx vy dur
    set dt [expr {min($t - $t0, $dur)}]
    return [list [expr {$x + $vx * $dt}] [expr {$y + $vy * $dt}]]
}
