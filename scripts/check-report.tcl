# tclsh check-report.tcl MINT.jsonl NS_STATUS NS_LOG: the report of
# `./mint check` from a run on the virtual twin. Prints every move that would
# fail or be blocked, every pause, halt and near miss with its time, a
# replay's fidelity figures and how long the real run will take; exits 1
# when something would fail.
lassign $argv jsonl status log

source [file join [file dirname [info script]] runlog.tcl]
interp alias {} get {} runlog-get

set failed 0
set recs [expr {[file readable $jsonl] ? [runlog-records $jsonl] : {}}]
set radius [expr {[file readable $jsonl] ? [runlog-radius $jsonl] : 6.7}]
set end 0.0
set fail_lines {}; set blocked_lines {}; set moved_lines {}; set pause_lines {}; set fidelity_lines {}
set pose_source ""; set fidelity_said ""; set why_not_model ""
foreach r $recs {
    set t [get $r t 0]
    if {[get $r type] eq "testbed"} { set pose_source [get $r pose_source] }
    if {[get $r type] eq "twin"} { set why_not_model [get $r why_not_model] }
    if {[get $r type] eq "event" && [get $r kind] eq "fidelity" && $fidelity_said eq ""} { set fidelity_said [get $r detail] }
    if {$t > $end} { set end $t }
    switch -- [get $r type] {
        outcome {
            set reason [get $r reason]
            set who "node [get $r node ?] ([get $r robot]) move [get $r id]"
            if {$reason eq "blocked"} {
                lappend blocked_lines [format "  %8.2f s  %s blocked" $t $who]
            } elseif {$reason ni {arrived superseded}} {
                lappend fail_lines [format "  %8.2f s  %s would fail: %s" $t $who $reason]
            }
        }
        replay {
            if {[get $r kind] eq "refused"} {
                lappend blocked_lines [format "  %8.2f s  node %s's leg refused: %s" $t [get $r node] [get $r detail]]
            } elseif {[get $r kind] eq "target_moved"} {
                lappend moved_lines [format "  %s: node %s's waypoint moved %.1f m to the nearest reachable point (%s)" \
                    [get $r where] [get $r node] [get $r moved_m] [get $r detail]]
            }
        }
        event {
            if {[get $r kind] in {pause halt lost fault}} {
                lappend pause_lines [format "  %8.2f s  %-5s %s: %s" $t [get $r kind] [get $r robot] [get $r detail]]
            }
        }
        fidelity {
            lappend fidelity_lines [format "  node %-3s mean %.2f m, max %.2f m, waypoints late by %.2f s (max %.2f), late %.0f %%, blocked %.0f %%, %s slow legs" \
                [get $r node] [get $r mean_m] [get $r max_m] [get $r mean_late_s] [get $r max_late_s] \
                [expr {100 * [get $r late_share]}] [expr {100 * [get $r blocked_share]}] [get $r slow_legs]]
        }
    }
}
# Near misses: centres closer than a diameter and 2 in, once per pair and episode.
set near_lines {}
foreach e [runlog-close-pairs $recs [expr {2 * $radius + 2}]] {
    lassign $e t a b d
    lappend near_lines [format "  %8.2f s  %s and %s %.1f in apart (centres; a diameter is %.1f in)" $t $a $b $d [expr {2 * $radius}]]
}
proc section {title lines {none "none"}} {
    puts "$title:"
    if {[llength $lines]} { puts [join $lines \n] } else { puts "  $none" }
}
if {$status != 0} {
    set failed 1
    set tail {}
    if {[file readable $log]} {
        set f [open $log]; set lines [split [string trimright [read $f]] \n]; close $f
        # The error itself (ns prints "ns: COMMAND: message" before the stack).
        set tail [lrange [lsearch -all -inline -regexp $lines {^ns: }] 0 2]
        if {![llength $tail]} { set tail [lrange $lines end-4 end] }
    }
    lappend fail_lines "  the script ended with an error (status $status):" {*}[lmap l $tail {string cat "    " $l}]
}
if {[llength $fail_lines]} { set failed 1 }
section "would fail" $fail_lines
section "blocked" $blocked_lines
section "pauses and halts" $pause_lines
section "near misses" $near_lines
if {[llength $moved_lines]} { section "replay waypoints in obstacles (fitted)" $moved_lines }
if {[llength $fidelity_lines]} { section "replay fidelity (distance from the intended trajectory, simulation metres)" $fidelity_lines }
puts [format "duration: %.1f s of simulated time; on the hardware, in real time, at least %.1f s (plus staging and set-up)" $end $end]
# Which fidelity the twin ran, and what that cannot promise.
switch -- $pose_source {
    model {
        puts "fidelity: pose_source model: the real drivers, virtual Roombas (SCI/OI bytes), controller and planner, in virtual time; poses from the tracker's measured error model, no camera frame rendered ($fidelity_said)"
        puts "not promised: real timing (the hardware runs on the wall clock), the hardware's own tracking (the error model was measured on virtual cameras: no lighting, blur, occlusion or camera faults), wheel slip and battery differ."
    }
    ground-truth {
        puts "fidelity: pose_source ground-truth: the kinematic model, not the error model ([expr {$why_not_model eq "" ? "the testbed asks for it" : $why_not_model}]); it turns and drives ideally, in virtual time"
        puts "not promised: the kinematic model has no driver, tracker or wheel slip; real timing, tracking and wheel slip differ."
    }
    default {
        puts "fidelity: [expr {$pose_source eq "" ? "unknown (no testbed record)" : "pose_source $pose_source"}]"
        puts "not promised: real timing, tracking and wheel slip differ from the twin."
    }
}
puts [expr {$failed ? "check: something would fail" : "check: nothing would fail"}]
exit $failed
