# examples/aodv-break.tcl: the route breaks within a CBR interval and the
# MAC's retries of the tracked position leaving range, and heals within
# AODV's MAX_RREQ_TIMEOUT (10 s) and a request's round trip of re-entry; no
# packet is delivered while the relay is out of range.
source [file join [file dirname [info script]] checklib.tcl]
set text [log-text]
expect {[regexp {left range at ([0-9.]+) s; route broke \(first drop\) at ([0-9.]+) s} $text -> left broke]} "break found"
expect {[regexp {re-entered range at ([0-9.]+) s; route healed \(first delivery\) at ([0-9.]+) s} $text -> entered healed]} "heal found"
expect {$broke >= $left - 0.05 && $broke - $left < 0.5} "break $broke s vs leaving at $left s"
expect {$healed >= $entered && $healed - $entered < 10.0 + 0.5} "heal $healed s vs re-entry at $entered s"
set f [open trace.tr]
while {[gets $f line] >= 0} {
    if {[regexp {^r ([0-9.]+) _2_ AGT .* cbr } $line -> t] && $t > $left + 0.05 && $t < $entered} {
        fail "a packet reached node 2 at $t s while the relay was out of range ($left..$entered s)"
    }
}
close $f
puts "check_aodv_break: ok, break [format %.3f [expr {$broke - $left}]] s after leaving, heal [format %.3f [expr {$healed - $entered}]] s after re-entry"
