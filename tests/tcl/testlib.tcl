# Helpers for the Tcl end-to-end tests (run by tests/tcl/run-ns-test.sh in
# a scratch directory; ns exits non-zero on the first failed check).

proc check {cond message} {
    if {![uplevel 1 [list expr $cond]]} {
        puts stderr "FAIL: $message"
        exit 1
    }
}

# The script must raise a Tcl error whose message matches the glob pattern.
proc check-error {script pattern} {
    if {![catch {uplevel 1 $script} msg]} {
        puts stderr "FAIL: no error from: $script"
        exit 1
    }
    if {![string match $pattern $msg]} {
        puts stderr "FAIL: $script\n  error: $msg\n  expected: $pattern"
        exit 1
    }
    puts "ok: $script -> $msg"
}

# A wireless scenario like any ns-2 script: nn MobileNodes on the arena's field.
proc wireless-scenario {nn} {
    global ns node_ tracefd namfd
    set ns [new Simulator]
    set tracefd [open trace.tr w]
    set namfd [open trace.nam w]
    $ns trace-all $tracefd
    $ns namtrace-all-wireless $namfd 1152 960
    set topo [new Topography]
    $topo load_flatgrid 1152 960
    create-god $nn
    $ns node-config -adhocRouting DSDV -llType LL -macType Mac/802_11 \
        -ifqType Queue/DropTail/PriQueue -ifqLen 50 -antType Antenna/OmniAntenna \
        -propType Propagation/TwoRayGround -phyType Phy/WirelessPhy \
        -channel [new Channel/WirelessChannel] -topoInstance $topo \
        -agentTrace ON -routerTrace OFF -macTrace OFF -movementTrace ON
    for {set i 0} {$i < $nn} {incr i} {
        set node_($i) [$ns node]
        $node_($i) random-motion 0
    }
}

# The records of mint.jsonl of the given type, each as a dict (flat fields only).
proc jsonl-records {type} {
    set f [open mint.jsonl r]
    set out {}
    while {[gets $f line] >= 0} {
        if {![string match "*\"type\":\"$type\"*" $line]} { continue }
        set rec {}
        foreach {all key value} [regexp -all -inline {"([a-z_]+)":("[^"]*"|-?[0-9.eE+-]+|true|false)} $line] {
            dict set rec $key [string trim $value \"]
        }
        lappend out $rec
    }
    close $f
    return $out
}

# The trace's M lines for a node: list of {t x y}.
proc trace-moves {node} {
    global tracefd
    flush $tracefd
    set f [open trace.tr r]
    set out {}
    while {[gets $f line] >= 0} {
        if {[regexp {^M ([0-9.]+) (\d+) \(([-0-9.]+), ([-0-9.]+),} $line -> t n x y] && $n == $node} {
            lappend out [list $t $x $y]
        }
    }
    close $f
    return $out
}
