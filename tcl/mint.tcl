# MiNT mobility: the Tcl surface, embedded in ns after ns-lib.tcl.
#
#   mint-testbed FILE              load the testbed (YAML); one per simulation
#   mint-testbed-needs-real-time FILE
#                                  1 if FILE names real cameras (then
#                                  "$ns use-scheduler RealTime" first), else 0
#   $node mint-attach ROBOT        this node rides that robot
#   $node mint-move x y ?speed?    go there (simulation metres, m/s), now;
#                                  returns the request id. Use $ns at.
#   $node mint-on-arrival SCRIPT   run SCRIPT with "id result x y" appended
#                                  when a move ends (result: arrived, or why not)
#   $node mint-position            "x y heading_deg" last tracked
#   mint-replay FILE               setdest / BonnMotion movements as mint-move

# Files named relative to the experiment script's directory are found too.
proc mint-resolve-path {file} {
    if {[file pathtype $file] ne "relative" || [file exists $file]} {
        return [file normalize $file]
    }
    global env
    if {[info exists env(MINT_SCRIPT_DIR)]} {
        set candidate [file join $env(MINT_SCRIPT_DIR) $file]
        if {[file exists $candidate]} { return [file normalize $candidate] }
    }
    set script [info script]
    if {$script ne ""} {
        set candidate [file join [file dirname $script] $file]
        if {[file exists $candidate]} { return [file normalize $candidate] }
    }
    return $file
}

# Where outputs go: ./mint run sets MINT_OUT_DIR; otherwise the current directory.
proc mint-output {name} {
    global env
    if {[info exists env(MINT_OUT_DIR)]} {
        file mkdir $env(MINT_OUT_DIR)
        return [file join $env(MINT_OUT_DIR) $name]
    }
    return $name
}

# "real-time" under "$ns use-scheduler RealTime", else "virtual-time".
proc mint-scheduler-mode {} {
    set sims [Simulator info instances]
    if {[llength $sims] == 0} { return virtual-time }
    set scheduler [[lindex $sims 0] set scheduler_]
    if {[$scheduler info class] eq "Scheduler/RealTime"} { return real-time }
    return virtual-time
}

proc mint-testbed {args} {
    global mint_testbed_
    if {[llength $args] != 1} { error "mint-testbed: wrong # args: should be \"mint-testbed FILE\"" }
    if {[info exists mint_testbed_]} { error "mint-testbed: a testbed is already loaded" }
    set tb [new MintTestbed]
    if {[catch {$tb cmd load [mint-resolve-path [lindex $args 0]] [mint-output mint.jsonl] [mint-scheduler-mode]} msg]} {
        delete $tb
        error $msg
    }
    set mint_testbed_ $tb
    return $tb
}

# 1 if the testbed file names real cameras (hardware): the script must then
# run on the wall clock, "$ns use-scheduler RealTime" before mint-testbed.
proc mint-testbed-needs-real-time {args} {
    if {[llength $args] != 1} { error "mint-testbed-needs-real-time: wrong # args: should be \"mint-testbed-needs-real-time FILE\"" }
    set tb [new MintTestbed]
    set failed [catch {$tb cmd needs-real-time [mint-resolve-path [lindex $args 0]]} result]
    delete $tb
    if {$failed} { error $result }
    return $result
}

proc mint-current-testbed {command} {
    global mint_testbed_
    if {![info exists mint_testbed_]} {
        error "$command: no testbed loaded: call \"mint-testbed FILE\" first"
    }
    return $mint_testbed_
}

# Defined on Node so that a wired node gets our error, not "unknown method".
Node instproc mint-attach {args} {
    return [[mint-current-testbed mint-attach] cmd attach $self {*}$args]
}
Node instproc mint-move {args} {
    return [[mint-current-testbed mint-move] cmd move $self {*}$args]
}
Node instproc mint-on-arrival {args} {
    return [[mint-current-testbed mint-on-arrival] cmd on-arrival $self {*}$args]
}
Node instproc mint-position {args} {
    return [[mint-current-testbed mint-position] cmd position $self {*}$args]
}
Node instproc mint-robot {args} {
    return [[mint-current-testbed mint-robot] cmd robot $self {*}$args]
}
# (The calls above use "cmd" so that the C++ error message reaches the script
# unchanged, instead of tclcl's generic "error when calling class ...".)

# ns-2.35 gives the RealTime scheduler no defaults for two class variables it
# shares with the Calendar scheduler (it warns at "use-scheduler RealTime");
# use the Calendar scheduler's.
Scheduler/RealTime set adjust_new_width_interval_ [Scheduler/Calendar set adjust_new_width_interval_]
Scheduler/RealTime set min_bin_width_ [Scheduler/Calendar set min_bin_width_]
