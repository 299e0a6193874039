# MiNT mobility: the Tcl surface, embedded in ns after ns-lib.tcl.
#
#   mint-testbed FILE              load the testbed (YAML); one per simulation
#   mint-testbed-needs-real-time FILE
#                                  1 if FILE names real cameras (then
#                                  "$ns use-scheduler RealTime" first), else 0
#   $node mint-attach ROBOT        this node rides that robot
#   $node mint-move x y ?speed? ?-strict?
#                                  go there (simulation metres, m/s), now;
#                                  returns the request id. Use $ns at.
#                                  -strict: refuse a target other robots block
#   $node mint-on-arrival SCRIPT   run SCRIPT with "id result x y" appended
#                                  when a move ends (result: arrived, blocked,
#                                  superseded, or why it failed)
#   $node mint-position            "x y heading_deg" last tracked
#   mint-replay FILE               setdest / BonnMotion movements as mint-move
#   mint-param NAME DEFAULT        a named parameter of the experiment: the
#                                  value ./mint sweep --set NAME=... gives this
#                                  run, else DEFAULT
#   mint-report NAME VALUE         a figure of the experiment's own, logged as
#                                  a "report" record in mint.jsonl (./mint
#                                  sweep tabulates them per run)
#   MINT_SEED (environment)        a replica's seed (./mint sweep sets it):
#                                  replaces the testbed file's seed and seeds
#                                  ns-2's defaultRNG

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

# 1 under ./mint check (MINT_CHECK in the environment): experiments run on
# their testbed's virtual twin.
proc mint-checking {} {
    global env
    return [expr {[info exists env(MINT_CHECK)] && $env(MINT_CHECK) ne "" && $env(MINT_CHECK) ne "0"}]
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
    set seed {}
    global env
    if {[info exists env(MINT_SEED)]} { set seed [list $env(MINT_SEED)] }
    # ./mint check: the testbed's virtual twin (kinematic model, virtual time).
    set twin [expr {[mint-checking] ? "twin" : ""}]
    if {[catch {$tb cmd load [mint-resolve-path [lindex $args 0]] [mint-output mint.jsonl] [mint-scheduler-mode] {*}$seed {*}$twin} msg]} {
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
    if {[mint-checking]} { return 0 }  ;# the twin runs in virtual time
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
    set result [[mint-current-testbed mint-attach] cmd attach $self {*}$args]
    mint-radio-attach $self [lindex $args 0]  ;# tcl/mint-radio.tcl: hybrid nodes
    return $result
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

# A sweep's replica seed also drives ns-2's own random numbers (traffic, MAC).
if {[info exists env(MINT_SEED)]} {
    # (ns-2 takes seed 0 as "pick one from the clock": not a replica.)
    if {![string is wideinteger -strict $env(MINT_SEED)] || $env(MINT_SEED) < 1 || $env(MINT_SEED) > 2147483647} {
        error "MINT_SEED: \"$env(MINT_SEED)\" is not a seed (a whole number 1..2147483647)"
    }
    $defaultRNG seed $env(MINT_SEED)
}

# A named parameter of the experiment: ./mint sweep --set NAME=V1,V2 runs the
# script once per value with MINT_PARAM_NAME=V in the environment.
proc mint-param {args} {
    if {[llength $args] != 2} { error "mint-param: wrong # args: should be \"mint-param NAME DEFAULT\"" }
    lassign $args name default
    if {![regexp {^[A-Za-z_][A-Za-z0-9_]*$} $name]} {
        error "mint-param: name \"$name\" must be letters, digits and _ (not starting with a digit)"
    }
    global env
    if {[info exists env(MINT_PARAM_$name)]} { return $env(MINT_PARAM_$name) }
    return $default
}

# A figure of the experiment's own (delivery ratio, delay, ...), logged as
# {"type":"report","name":NAME,"value":VALUE} in mint.jsonl at the current time.
proc mint-report {args} {
    if {[llength $args] != 2} { error "mint-report: wrong # args: should be \"mint-report NAME VALUE\"" }
    return [[mint-current-testbed mint-report] cmd report {*}$args]
}

# An uncaught error in an event: tclcl reports it through tkerror, which
# prints it and exits 1. The exit stops the robots as any end of the run
# does (MintTestbed's exit handler); this says why in mint.jsonl's "end".
if {[info procs tkerror] ne "" && [info procs mint-ns-tkerror] eq ""} {
    rename tkerror mint-ns-tkerror
    proc tkerror {msg} {
        global mint_testbed_
        if {[info exists mint_testbed_]} { catch {$mint_testbed_ cmd end-reason "error: $msg"} }
        uplevel 1 [list mint-ns-tkerror $msg]
    }
}
