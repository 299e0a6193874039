# mint-replay FILE ?-format setdest|bonnmotion? ?-nodes ARRAY?
#
# Replays a movement file through mint-move. setdest/ns-2 movement files
# ("$ns_ at T \"$node_(i) setdest x y v\"", "$node_(i) set X_ x") and
# BonnMotion's native format (one line per node: t1 x1 y1 t2 x2 y2 ...).
# Nodes are looked up in the global array node_ (ns-2's convention) unless
# -nodes names another. A robot cannot teleport: a file's initial position
# becomes a move at time 0. Returns the number of moves scheduled.
proc mint-replay {file args} {
    set format ""
    set array node_
    foreach {opt value} $args {
        switch -- $opt {
            -format { set format $value }
            -nodes  { set array $value }
            default { error "mint-replay: unknown option \"$opt\": use -format setdest|bonnmotion or -nodes ARRAY" }
        }
    }
    set path [mint-resolve-path $file]
    if {![file readable $path]} { error "mint-replay: cannot read movement file \"$file\"" }
    set f [open $path r]
    set lines [split [read $f] \n]
    close $f
    if {$format eq ""} {
        set format bonnmotion
        foreach line $lines {
            if {[regexp {setdest|set [XY]_} $line]} { set format setdest; break }
        }
    }
    switch -- $format {
        setdest    { return [mint-replay-setdest $path $lines $array] }
        bonnmotion { return [mint-replay-bonnmotion $path $lines $array] }
        default    { error "mint-replay: unknown format \"$format\": use setdest or bonnmotion" }
    }
}

proc mint-replay-node {array index where} {
    upvar #0 $array nodes
    if {![info exists nodes($index)]} { error "mint-replay: $where: there is no node ${array}($index)" }
    return $nodes($index)
}

# One scheduled mint-move; validated now so a bad file fails before the run.
proc mint-replay-schedule {t node x y speed where} {
    set ns [Simulator instance]
    if {[catch {[mint-current-testbed mint-replay] cmd check-move $node $x $y {*}$speed} msg]} {
        error "mint-replay: $where: $msg"
    }
    $ns at $t [list $node mint-move $x $y {*}$speed]
}

proc mint-replay-setdest {path lines array} {
    set n 0
    set initial {}
    set lineno 0
    foreach line $lines {
        incr lineno
        set where "[file tail $path]:$lineno"
        if {[regexp {^\s*\$ns_? at ([-0-9.eE+]+) "\$node_\((\d+)\) setdest ([-0-9.eE+]+) ([-0-9.eE+]+) ([-0-9.eE+]+)"} \
                $line -> t i x y v]} {
            if {$v <= 0} { continue }   ;# a pause: the robot simply stays
            mint-replay-schedule $t [mint-replay-node $array $i $where] $x $y $v $where
            incr n
        } elseif {[regexp {^\s*\$node_\((\d+)\) set ([XY])_ ([-0-9.eE+]+)} $line -> i axis value]} {
            dict set initial $i $axis $value
            dict set initial $i where $where
        }
    }
    dict for {i pos} $initial {
        if {[dict exists $pos X] && [dict exists $pos Y]} {
            mint-replay-schedule 0.0 [mint-replay-node $array $i [dict get $pos where]] \
                [dict get $pos X] [dict get $pos Y] {} [dict get $pos where]
            incr n
        }
    }
    return $n
}

proc mint-replay-bonnmotion {path lines array} {
    set n 0
    set index 0
    set lineno 0
    foreach line $lines {
        incr lineno
        set where "[file tail $path]:$lineno"
        set values [regexp -all -inline {\S+} $line]
        if {[llength $values] == 0 || [string index [lindex $values 0] 0] eq "#"} { continue }
        if {[llength $values] % 3 != 0} { error "mint-replay: $where: expected triples \"t x y\", got [llength $values] numbers" }
        foreach v $values {
            if {![string is double -strict $v]} { error "mint-replay: $where: \"$v\" is not a number" }
        }
        set node [mint-replay-node $array $index $where]
        lassign [lrange $values 0 2] t0 x0 y0
        mint-replay-schedule $t0 $node $x0 $y0 {} $where
        incr n
        foreach {t x y} [lrange $values 3 end] {
            set d [expr {hypot($x - $x0, $y - $y0)}]
            if {$t <= $t0} { error "mint-replay: $where: time $t does not increase" }
            if {$d > 0} {
                mint-replay-schedule $t0 $node $x $y [expr {$d / ($t - $t0)}] $where
                incr n
            }
            lassign [list $t $x $y] t0 x0 y0
        }
        incr index
    }
    return $n
}
