# Helpers for the --check scripts (tclsh in an example's output directory).
source [file join [file dirname [info script]] .. .. scripts runlog.tcl]
proc fail {msg} { puts stderr "FAIL: $msg"; exit 1 }
proc expect {cond msg} { if {![uplevel 1 [list expr $cond]]} { fail $msg } }
set recs [runlog-records mint.jsonl]
proc of-type {type} {
    global recs
    return [lmap r $recs { expr {[runlog-get $r type] eq $type ? $r : [continue]} }]
}
proc log-text {} { set f [open out.log]; set t [read $f]; close $f; return $t }
