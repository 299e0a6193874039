# mint-replay FILE ?-format setdest|ns|bonnmotion? ?-nodes ARRAY? ?-fit?
#             ?-params FILE? ?-stage place|drive|none?
#
# Replays an ordinary ns-2 movement file on the testbed, with setdest's
# semantics: a leg starts at its "$ns_ at" time, from wherever the node is
# then, at its speed; a node rests between legs. Formats: what ns-2's setdest
# writes (and BonnMotion's ns-2 export, "bm NSFile": the same lines), and
# BonnMotion's native file (one line per node: t1 x1 y1 t2 x2 y2 ...).
#
#   -fit     maps the file's field (setdest's "max x"/"max y" header, the
#            BonnMotion .params file, else the bounding box of every position)
#            onto the part of the arena a robot's centre reaches; the script
#            keeps its metres.
#   -stage   where the robots are before the scenario's first second:
#            place (virtual testbed: they start at the file's initial
#            positions, the default there), drive (they drive there first and
#            the scenario starts when all are there, the default on hardware),
#            none (the initial position is an ordinary first move at 0).
#
# Nodes that ride no robot keep the file's movements as ns-2's own setdest.
# A leg slower than the robot can drive is driven at its minimum speed and
# the robot waits until the leg would have ended. A move the testbed refuses
# because of other robots is logged and counted as blocked, not an error.
# Returns the number of legs scheduled on robots.
proc mint-replay {file args} {
    set opt [dict create -format "" -nodes node_ -fit 0 -params "" -stage ""]
    for {set i 0} {$i < [llength $args]} {incr i} {
        set name [lindex $args $i]
        switch -- $name {
            -fit { dict set opt -fit 1 }
            -format - -nodes - -params - -stage {
                if {$i + 1 >= [llength $args]} { error "mint-replay: option $name needs a value" }
                dict set opt $name [lindex $args [incr i]]
            }
            default {
                error "mint-replay: unknown option \"$name\": use -format setdest|ns|bonnmotion, -nodes ARRAY, -fit, -params FILE or -stage place|drive|none"
            }
        }
    }
    set tb [mint-current-testbed mint-replay]
    set path [mint-resolve-path $file]
    if {![file readable $path]} { error "mint-replay: cannot read movement file \"$file\"" }
    set f [open $path r]
    set text [read $f]
    close $f
    set format [dict get $opt -format]
    if {$format eq ""} {
        set format bonnmotion
        foreach line [split $text \n] {
            if {[regexp {setdest|set [XY]_} $line]} { set format setdest; break }
        }
    }
    # BonnMotion's parameter file: the field, and whether positions are 3-D.
    lassign {{} 2} field dim
    set params_path [mint-replay-params-file $path [dict get $opt -params]]
    if {$params_path ne ""} { lassign [mint-replay-read-params $params_path] field dim }
    set field_from [expr {$field eq "" ? "" : "its parameter file [file tail $params_path]"}]
    switch -- $format {
        setdest - ns { set scenario [mint-replay-parse setdest [file tail $path] $text] }
        bonnmotion   { set scenario [mint-replay-parse bonnmotion [file tail $path] $text $dim] }
        default      { error "mint-replay: unknown format \"$format\": use setdest, ns or bonnmotion" }
    }
    if {[dict get $scenario field] eq ""} {
        dict set scenario field $field
        dict set scenario field_from $field_from
    } else {
        dict set scenario field_from "its header"
    }
    return [mint-replay-run $tb $path $scenario $opt]
}

# --- parsing: "mint-replay-parse" (ns2-mint/replay_parse.*) reads the
# files; a scenario is a dict: field {xlo ylo xhi yhi} or {}, nodes
# {index {initial {X x Y y where} legs {{t x y v where} ...}}}.

# BonnMotion's .params file: "x=1150.0" lines (its ns-2 export's .ns_params:
# "set val(x) 1150.0"). Returns {field dim}: the field {0 0 x y} or {}, and
# the number of coordinates per position (2 or 3).
proc mint-replay-read-params {path} {
    set f [open $path r]
    set text [read $f]
    close $f
    return [mint-replay-parse params [file tail $path] $text]
}

# The parameter file of a movement file: -params, else the BonnMotion
# sibling (x.movements: x.params; x.ns_movements: x.ns_params), else "".
proc mint-replay-params-file {path given} {
    if {$given ne ""} {
        set p [mint-resolve-path $given]
        if {![file readable $p]} { error "mint-replay: cannot read BonnMotion parameter file \"$given\"" }
        return $p
    }
    foreach {suffix params} {.movements .params .ns_movements .ns_params} {
        if {[string match *$suffix $path]} {
            set p "[string range $path 0 end-[string length $suffix]]$params"
            if {[file readable $p]} { return $p }
        }
    }
    return ""
}

# --- running a parsed scenario.

proc mint-replay-run {tb path scenario opt} {
    set ns [Simulator instance]
    set array [dict get $opt -nodes]
    upvar #0 $array nodes
    set nodes_dict [dict get $scenario nodes]
    # Which nodes ride robots.
    set riding {}
    set ground {}
    dict for {i node} $nodes_dict {
        if {![info exists nodes($i)]} {
            set where [expr {[dict exists $node initial] ? [dict get $node initial where] : [lindex [dict get $node legs] 0 4]}]
            error "mint-replay: $where: there is no node ${array}($i)"
        }
        if {[catch {$nodes($i) mint-robot} robot]} { lappend ground $i } else { lappend riding $i $robot }
    }
    if {[dict get $opt -fit]} { mint-replay-fit $tb $scenario }
    set stage [dict get $opt -stage]
    if {$stage eq ""} { set stage [expr {[mint-replay-can-place $tb] ? "place" : "drive"}] }
    if {$stage ni {place drive none}} { error "mint-replay: unknown staging \"$stage\": use place, drive or none" }

    # Every robot leg checked now, so that a bad file fails before the run.
    set legs 0
    foreach {i robot} $riding {
        lassign [$tb cmd replay-speed-limits $nodes($i)] vmin vmax
        set checked {}
        set node [dict get $nodes_dict $i]
        if {[dict exists $node initial] && $stage eq "none"} {
            set p [dict get $node initial]
            if {[dict get $opt -fit]} {
                lassign [mint-replay-reachable $tb $nodes($i) $i [dict get $p X] [dict get $p Y] {} [dict get $p where]] gx gy
                dict set nodes_dict $i initial GX $gx
                dict set nodes_dict $i initial GY $gy
            } else {
                mint-replay-check $tb $nodes($i) [dict get $p X] [dict get $p Y] {} [dict get $p where]
            }
        }
        foreach leg [expr {[dict exists $node legs] ? [dict get $node legs] : {}}] {
            lassign $leg t x y v where
            set slow [expr {$v > 0 && $v < $vmin}]
            set drive [expr {$slow ? $vmin : $v}]
            # The robot drives to (gx, gy); the intended trajectory keeps the file's (x, y).
            lassign [list $x $y] gx gy
            if {$v > 0} {
                if {[dict get $opt -fit]} {
                    lassign [mint-replay-reachable $tb $nodes($i) $i $x $y $drive $where] gx gy
                } else {
                    mint-replay-check $tb $nodes($i) $x $y $drive $where
                }
            }
            lappend checked [list $t $x $y $v $drive $slow $where $gx $gy]
            incr legs
        }
        dict set nodes_dict $i checked $checked
    }
    set names {}
    foreach {i robot} $riding { lappend names "[$nodes($i) id]:$robot" }
    set n [llength $names]
    set said "[file tail $path]: $n [expr {$n == 1 ? "node rides a robot" : "nodes ride robots"}] ([join $names {, }])"
    if {[llength $ground]} { append said "; [llength $ground] ride none and keep ns-2's setdest: nodes [join $ground {, }]" }
    puts "mint-replay: $said"
    $tb cmd replay-note replay [mint-replay-json file [file tail $path] riding [lmap {i r} $riding {set i}] \
                                    robots [lmap {i r} $riding {set r}] ground $ground legs $legs stage $stage]

    foreach i $ground { mint-replay-ground $ns $nodes($i) [dict get $nodes_dict $i] }
    # The replay's own view: index -> {object robot initial checked}.
    set replayed [dict create]
    foreach {i robot} $riding {
        set node [dict get $nodes_dict $i]
        dict set replayed $i [dict create object $nodes($i) checked [dict get $node checked] \
                                  initial [expr {[dict exists $node initial] ? [dict get $node initial] : {}}]]
    }
    switch -- $stage {
        place { mint-replay-place $tb $replayed; mint-replay-schedule $tb $replayed 0.0 }
        none  { mint-replay-first-moves $tb $replayed; mint-replay-schedule $tb $replayed 0.0 }
        drive { mint-replay-drive $tb $replayed }
    }
    return $legs
}

# A JSON object from key value pairs; lists of numbers become arrays.
proc mint-replay-json {args} {
    set parts {}
    foreach {k v} $args {
        if {$k in {riding robots ground from_m to_m}} {
            # Arrays even of one element (a single riding node is [0], not 0).
            set items [lmap x $v { expr {[string is double -strict $x] ? $x : "\"$x\""} }]
            lappend parts "\"$k\":\[[join $items ,]\]"
        } elseif {[string is double -strict $v]} {
            lappend parts "\"$k\":$v"
        } else {
            lappend parts "\"$k\":\"[string map {\\ \\\\ \" \\\"} $v]\""
        }
    }
    return "{[join $parts ,]}"
}

proc mint-replay-check {tb node x y speed where} {
    if {[catch {$tb cmd check-move $node $x $y {*}$speed} msg]} { error "mint-replay: $where: $msg" }
}

# A fitted replay's waypoint the robot cannot stand on (inside an obstacle
# or too close to one: the fit maps the field, not the obstacles) is no
# error: the robot drives to the nearest point where it can stand, and a
# "replay" record (kind target_moved) and the terminal say so. Returns the
# point to drive to; what is impossible whatever the target (a speed) stays
# an error.
proc mint-replay-reachable {tb node index x y speed where} {
    if {![catch {$tb cmd check-move $node $x $y {*}$speed} msg]} { return [list $x $y] }
    if {![string match "*obstacle*" $msg]} { error "mint-replay: $where: $msg" }
    if {[catch {$tb cmd replay-reachable $x $y} near]} { error "mint-replay: $where: $msg; and $near" }
    lassign $near nx ny off
    mint-replay-check $tb $node $nx $ny $speed $where
    set why [string map {"mint-move: " ""} $msg]
    puts [format "mint-replay: %s: node %s's waypoint (%.1f, %.1f): %s; it drives to the nearest reachable point (%.1f, %.1f), %.1f m off" \
              $where $index $x $y $why $nx $ny $off]
    $tb cmd replay-note replay [mint-replay-json kind target_moved node $index where $where \
                                    from_m [list $x $y] to_m [list $nx $ny] moved_m $off detail $why]
    return [list $nx $ny]
}

proc mint-replay-can-place {tb} {
    # Placing is rebuilding the virtual twin with other start poses: only an
    # embedded virtual testbed can; the check is the C++ side's.
    return [expr {[mint-scheduler-mode] eq "virtual-time"}]
}

proc mint-replay-fit {tb scenario} {
    set field [dict get $scenario field]
    if {$field eq ""} {
        set xs {}; set ys {}
        dict for {i node} [dict get $scenario nodes] {
            if {[dict exists $node initial]} { lappend xs [dict get $node initial X]; lappend ys [dict get $node initial Y] }
            foreach leg [expr {[dict exists $node legs] ? [dict get $node legs] : {}}] {
                lappend xs [lindex $leg 1]; lappend ys [lindex $leg 2]
            }
        }
        if {![llength $xs]} { error "mint-replay: -fit: the file has no positions" }
        set xs [lsort -real $xs]; set ys [lsort -real $ys]
        set field [list [lindex $xs 0] [lindex $ys 0] [lindex $xs end] [lindex $ys end]]
        set from "the bounding box of its positions"
    } else {
        set from [dict get $scenario field_from]
    }
    if {[catch {$tb cmd replay-fit {*}$field} said]} { error "mint-replay: -fit: $said" }
    puts "mint-replay: fit ($from): $said"
}

# The robots' wanted initial positions: "index x y ..." for replay-stage.
proc mint-replay-wanted {replayed} {
    set wanted {}
    dict for {i r} $replayed {
        set p [dict get $r initial]
        if {$p ne ""} { lappend wanted $i [dict get $p X] [dict get $p Y] }
    }
    return $wanted
}

# The intended trajectories start at the file's initial positions.
proc mint-replay-initials {tb replayed} {
    dict for {i r} $replayed {
        set p [dict get $r initial]
        if {$p ne ""} { $tb cmd replay-initial [dict get $r object] [dict get $p X] [dict get $p Y] }
    }
}

proc mint-replay-staged {tb mode took said} {
    puts "mint-replay: $said"
    $tb cmd replay-note staging [mint-replay-json mode $mode duration_s $took detail $said]
}

# Virtual testbed: the robots start at the file's initial positions (as near
# as the others and the obstacles allow; the log says how far off).
proc mint-replay-place {tb replayed} {
    set wanted [mint-replay-wanted $replayed]
    if {![llength $wanted]} { return }
    if {[catch {$tb cmd replay-stage place $wanted} placed]} { error "mint-replay: staging: $placed" }
    set moved {}
    foreach {robot x y off} $placed {
        if {$off > 0.005} { lappend moved [format "%s %.1f m" $robot $off] }
    }
    set said "staged [expr {[llength $placed] / 4}] robots at the file's initial positions in 0 s (placed)"
    if {[llength $moved]} { append said "; kept apart from each other and the obstacles: [join $moved {, }] off" }
    mint-replay-staged $tb place 0 $said
    mint-replay-initials $tb $replayed
}

# -stage none: the initial position is the first move, at 0.
proc mint-replay-first-moves {tb replayed} {
    set ns [Simulator instance]
    mint-replay-initials $tb $replayed
    dict for {i r} $replayed {
        set p [dict get $r initial]
        if {$p eq ""} continue
        set goal [expr {[dict exists $p GX] ? [list [dict get $p GX] [dict get $p GY]] : [list [dict get $p X] [dict get $p Y]]}]
        $ns at 0.0 [list mint-replay-leg $tb [dict get $r object] [dict get $p X] [dict get $p Y] {} {} 0 {*}$goal]
    }
}

# Hardware: the robots drive to the initial positions first (conflicts
# resolved by the planner); the scenario starts, its times kept, once all
# are there.
proc mint-replay-drive {tb replayed} {
    set ns [Simulator instance]
    set wanted [mint-replay-wanted $replayed]
    if {![llength $wanted]} { mint-replay-schedule $tb $replayed 0.0; return }
    if {[catch {$tb cmd replay-stage plan $wanted} placed]} { error "mint-replay: staging: $placed" }
    foreach {i x y} $wanted {robot px py off} $placed {
        $ns at 0.0 [list mint-replay-stage-move [dict get $replayed $i object] $px $py]
    }
    $ns at 0.0 [list mint-replay-stage-wait $tb $replayed [$ns now]]
}

proc mint-replay-stage-move {node x y} {
    global mint_replay_staging_
    lappend mint_replay_staging_ [$node mint-move $x $y]
}

proc mint-replay-stage-wait {tb replayed t0} {
    global mint_replay_staging_
    set ns [Simulator instance]
    foreach id $mint_replay_staging_ {
        if {[$tb cmd replay-outcome $id] eq ""} {
            $ns at [expr {[$ns now] + 0.25}] [list mint-replay-stage-wait $tb $replayed $t0]
            return
        }
    }
    set took [expr {[$ns now] - $t0}]
    mint-replay-staged $tb drive $took [format \
        "staged %d robots by driving to the file's initial positions in %.1f s; the scenario starts at %.1f s" \
        [llength $mint_replay_staging_] $took [$ns now]]
    mint-replay-initials $tb $replayed
    mint-replay-schedule $tb $replayed [$ns now]
}

proc mint-replay-schedule {tb replayed offset} {
    set ns [Simulator instance]
    dict for {i r} $replayed {
        foreach leg [dict get $r checked] {
            lassign $leg t x y v drive slow where gx gy
            $ns at [expr {$t + $offset}] [list mint-replay-leg $tb [dict get $r object] $x $y $v $drive $slow $gx $gy]
        }
    }
}

# One leg, at its time: the move (to gx, gy: the waypoint, or the nearest
# point a robot can stand on), and its intended course (the file's x, y) for
# the fidelity figures. A speed of 0 ends the intended motion; the robot is
# not moved.
proc mint-replay-leg {tb node x y v drive slow {gx ""} {gy ""}} {
    set id 0
    if {$gx eq ""} { lassign [list $x $y] gx gy }
    if {$drive eq "" || $drive > 0} {
        if {[catch {$node mint-move $gx $gy {*}$drive} msg]} {
            # Only conflicts with other robots get here (the rest was checked
            # before the run): the leg is blocked, the experiment goes on.
            puts "mint-replay: t=[[Simulator instance] now]: node [$node id]'s leg refused: $msg"
            $tb cmd replay-refused $node $msg
        } else {
            set id $msg
        }
    }
    if {$v ne ""} { $tb cmd replay-leg $node $x $y $v $slow $id }
}

# A node without a robot: ns-2's own mobility, as the file says.
proc mint-replay-ground {ns node scenario} {
    if {[dict exists $scenario initial]} {
        $node set X_ [dict get $scenario initial X]
        $node set Y_ [dict get $scenario initial Y]
    }
    foreach leg [expr {[dict exists $scenario legs] ? [dict get $scenario legs] : {}}] {
        lassign $leg t x y v
        $ns at $t [list $node setdest $x $y $v]
    }
}

# The replay's fidelity figures so far (a table; also written to mint.jsonl
# at exit).
proc mint-fidelity {} {
    return [[mint-current-testbed mint-fidelity] cmd replay-fidelity]
}

# mint-setdest-to-testbed on|off: an existing script's own "$node setdest x y
# v" calls drive the node's robot (mint-move) when the node rides one. Off by
# default; nodes without a robot keep ns-2's setdest either way.
proc mint-setdest-to-testbed {state} {
    if {$state ni {on off}} { error "mint-setdest-to-testbed: use on or off, not \"$state\"" }
    global mint_setdest_to_testbed_
    set mint_setdest_to_testbed_ [expr {$state eq "on"}]
    return $state
}
set mint_setdest_to_testbed_ 0
Node/MobileNode instproc setdest {args} {
    global mint_setdest_to_testbed_
    if {$mint_setdest_to_testbed_ && [llength $args] == 3 && ![catch {$self mint-robot}]} {
        lassign $args x y v
        set tb [mint-current-testbed setdest]
        lassign [$tb cmd replay-speed-limits $self] vmin vmax
        if {$v > 0 && $v < $vmin} { set v $vmin }
        if {$v == 0} { return }
        return [$self mint-move $x $y $v]
    }
    return [$self cmd setdest {*}$args]
}
