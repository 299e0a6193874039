# Writes that fail end the run (driven by full_disk.sh on a 1 MiB tmpfs):
# r0 drives back and forth while MINT_FILL fills the disk:
#   trace  ns's own trace: CBR traffic, every packet's send traced by ns (C++)
#   jsonl  mint.jsonl: a mint-report every 10 ms of simulation
#   none   nothing more (full_disk.sh removes the out directory instead)
source [file join [file dirname [info script]] testlib.tcl]
wireless-scenario 2
mint-testbed [file join [file dirname [info script]] testbed-test.yaml]
$node_(0) mint-attach r0
$node_(1) mint-attach r1
proc back-and-forth {id result x y} {
    global ns node_
    set to [expr {$x < 400 ? 700 : 200}]
    $ns at [expr {[$ns now] + 0.1}] "$node_(0) mint-move $to 160 40"
}
$node_(0) mint-on-arrival back-and-forth
$ns at 0.5 "$node_(0) mint-move 700 160 40"
switch -- $env(MINT_FILL) {
    trace {
        set udp [new Agent/UDP]
        $ns attach-agent $node_(0) $udp
        set sink [new Agent/Null]
        $ns attach-agent $node_(1) $sink
        $ns connect $udp $sink
        set cbr [new Application/Traffic/CBR]
        $cbr set packetSize_ 512
        $cbr set interval_ 0.0005
        $cbr attach-agent $udp
        $ns at 0.1 "$cbr start"
    }
    jsonl {
        for {set i 1} {$i < 60000} {incr i} {
            $ns at [expr {$i * 0.01}] [list mint-report fill [string repeat x 200]]
        }
    }
    none {}
    default { error "MINT_FILL: unknown \"$env(MINT_FILL)\"" }
}
$ns at 600 {puts "FAIL: the disk never filled"; exit 0}
$ns run
