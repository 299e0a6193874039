# Hybrid experiments (radio/): a node whose robot names a radio in the
# testbed file keeps ns-2's upper layers and its link layer (LL, ARP,
# interface queue); its MAC and PHY become the robot's real radio
# (Mac/MintRadio, talking to the robot's mint-radiod). Nodes without a radio
# stay fully simulated, on a medium of their own: the two never hear each
# other, and the run warns when a script mixes them.

# One id per run: radio daemons drop frames of any other experiment.
proc mint-radio-experiment-id {} {
    global mint_radio_experiment_
    if {![info exists mint_radio_experiment_]} {
        set mint_radio_experiment_ [expr {([clock microseconds] ^ ([pid] << 44)) & 0x7fffffffffffffff}]
    }
    return $mint_radio_experiment_
}

# Called by mint-attach: rewires the node when its robot has a radio.
proc mint-radio-attach {node robot} {
    set tb [mint-current-testbed mint-attach]
    set radio [$tb cmd radio $robot]
    if {$radio eq ""} { return }
    global mint_radio_
    set ns [Simulator instance]
    if {[catch {$node set mac_(0)} mac] || [catch {$node set ifq_(0)} ifq] || [catch {$node set ll_(0)} ll]} {
        error "mint-attach: robot $robot has a radio, but node $node has no wireless interface to put it under"
    }
    set netif [$node set netif_(0)]
    set radio_mac [new Mac/MintRadio]
    $radio_mac addressing $mac
    set trace [$ns get-ns-traceall]
    if {$trace ne ""} { $radio_mac trace-channel $trace }
    $radio_mac cmd log [mint-output radio.jsonl]
    if {[catch {$radio_mac cmd connect $robot [$node id] {*}[lrange $radio 0 1] [mint-radio-experiment-id] {*}[lrange $radio 2 end]} msg]} {
        delete $radio_mac
        error "mint-attach: $msg"
    }
    # Down: the queue feeds the radio instead of the simulated MAC. Up: the
    # radio feeds the LL; the simulated PHY's receptions go nowhere.
    $ifq target $radio_mac
    $radio_mac up-target $ll
    $netif up-target [$ns set nullAgent_]
    set mint_radio_($node) $radio_mac
    if {[array size mint_radio_] == 1} { $ns at 0.0 "mint-radio-check-media" }
}

# At the start of the run: radio nodes and simulated wireless nodes are on
# different media.
proc mint-radio-check-media {} {
    global mint_radio_
    set simulated {}
    foreach n [Node/MobileNode info instances] {
        if {![info exists mint_radio_($n)]} { lappend simulated [$n id] }
    }
    if {[llength $simulated] > 0} {
        puts stderr "mint: warning: nodes [join $simulated {, }] stay on ns-2's simulated channel and\
                     nodes with real radios cannot hear them (nor they those)"
    }
}

# The radio MAC of a node ("" when it has none): for scripts and tests.
proc mint-radio-of {node} {
    global mint_radio_
    if {[info exists mint_radio_($node)]} { return $mint_radio_($node) }
    return ""
}
