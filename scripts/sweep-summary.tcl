# The summary of a sweep (scripts/sweep.sh):
#   sweep-summary.tcl SWEEP_DIR PLOT_FIGURES [T0 T1]
# Reads every run directory's manifest.json and mint.jsonl and writes
# summary.csv, summary.json and plot.svg (PLOT_FIGURES: comma-separated
# column names; empty: every mint-report figure, else final_err_mean_in).
# A table on stdout; T0/T1 (the sweep's wall clock) add runs per hour.
lassign $argv sweep plot_figures t0 t1

proc json_str {s} { return "\"[string map [list \\ \\\\ \" \\\" \n \\n] $s]\"" }
proc num_or_null {v} { return [expr {$v eq "" ? "null" : $v}] }

# Per run: a dict of columns; fixed ones first, then parameters and reports.
proc summarize {dir} {
    set row [dict create run [file tail $dir]]
    set mf [file join $dir manifest.json]
    if {![file exists $mf]} { return {} }
    set f [open $mf r]; set manifest [string trim [read $f]]; close $f
    dict set row manifest $manifest
    foreach key {seed exit wall_s} { regexp "\"$key\":(\[-0-9.eE+\]+)" $manifest -> v; dict set row $key $v }
    set params {}
    if {[regexp {"params":\{([^\}]*)\}} $manifest -> body]} {
        foreach {- k v} [regexp -all -inline {"([^"]+)":"([^"]*)"} $body] { lappend params $k $v }
    }
    dict set row params $params
    set sim 0; set moves 0; set arrived 0; set failed 0; set reasons {}
    set errs {}; set reports {}; set radius {}; set last {}
    set min_gap ""; set overlapping {}; set pose_source ""
    set log [file join $dir mint.jsonl]
    if {[file exists $log]} {
        set f [open $log r]
        while {[gets $f line] >= 0} {
            if {![regexp {"type":"([a-z_]+)"} $line -> type]} { continue }
            regexp {"t":([-0-9.eE+]+)} $line -> t
            if {$t > $sim} { set sim $t }
            switch -- $type {
                testbed {
                    regexp {"pose_source":"([^"]*)"} $line -> pose_source
                    foreach {- id r} [regexp -all -inline {"id":"([^"]+)","radius_in":([0-9.]+)} $line] {
                        dict set radius $id $r
                    }
                }
                request {
                    incr moves
                    regexp {"id":([0-9]+)} $line -> id
                    regexp {"target_in":\[([-0-9.eE+]+),([-0-9.eE+]+)\]} $line -> tx ty
                    set target($id) [list $tx $ty]
                }
                outcome {
                    regexp {"id":([0-9]+)} $line -> id
                    regexp {"reason":"([^"]*)"} $line -> reason
                    dict incr reasons $reason
                    if {[string match {*"arrived":true*} $line]} {
                        incr arrived
                        regexp {"x_in":([-0-9.eE+]+)} $line -> x
                        regexp {"y_in":([-0-9.eE+]+)} $line -> y
                        if {[info exists target($id)]} {
                            lassign $target($id) tx ty
                            lappend errs [expr {hypot($x - $tx, $y - $ty)}]
                        }
                    } else { incr failed }
                }
                pose {
                    regexp {"robot":"([^"]+)"} $line -> robot
                    regexp {"x_in":([-0-9.eE+]+)} $line -> x
                    regexp {"y_in":([-0-9.eE+]+)} $line -> y
                    dict set last $robot [list $x $y]
                    # Bodies apart: the gap to every other robot's last tracked pose.
                    dict for {other p} $last {
                        if {$other eq $robot} { continue }
                        lassign $p ox oy
                        set gap [expr {hypot($x - $ox, $y - $oy) - [dict get $radius $robot] - [dict get $radius $other]}]
                        if {$min_gap eq "" || $gap < $min_gap} { set min_gap $gap }
                        if {$gap < 0} { dict set overlapping [lsort [list $robot $other]] 1 }
                    }
                }
                report {
                    regexp {"name":"([^"]+)"} $line -> rname
                    if {[regexp {"value":"((?:[^"\\]|\\.)*)"} $line -> rvalue] ||
                        [regexp {"value":([-0-9.eE+]+)} $line -> rvalue]} { dict set reports $rname $rvalue }
                }
            }
        }
        close $f
    }
    set mean ""; set max ""
    if {[llength $errs]} {
        set mean [expr {[tcl::mathop::+ {*}$errs] / [llength $errs]}]
        set max [tcl::mathfunc::max {*}$errs]
    }
    dict set row sim_s $sim
    dict set row pose_source $pose_source
    dict set row moves $moves
    dict set row arrived $arrived
    dict set row failed $failed
    dict set row reasons $reasons
    dict set row final_err_mean_in [expr {$mean eq "" ? "" : [format %.4f $mean]}]
    dict set row final_err_max_in [expr {$max eq "" ? "" : [format %.4f $max]}]
    dict set row collisions [dict size $overlapping]
    dict set row min_gap_in [expr {$min_gap eq "" ? "" : [format %.3f $min_gap]}]
    dict set row reports $reports
    return $row
}

set rows {}
foreach dir [lsort -dictionary [glob -nocomplain -type d [file join $sweep *]]] {
    set row [summarize $dir]
    if {[llength $row]} { lappend rows $row }
}
if {![llength $rows]} { puts stderr "mint sweep: no finished runs in $sweep"; exit 1 }
set param_names {}; set report_names {}
foreach row $rows {
    foreach {k -} [dict get $row params] { if {$k ni $param_names} { lappend param_names $k } }
    foreach {k -} [dict get $row reports] { if {$k ni $report_names} { lappend report_names $k } }
}
set fixed {run seed exit wall_s sim_s pose_source moves arrived failed final_err_mean_in final_err_max_in collisions min_gap_in}

# CSV: one line per run.
set csv [open [file join $sweep summary.csv] w]
puts $csv [join [concat $fixed $param_names $report_names failed_reasons] ,]
foreach row $rows {
    set cells {}
    foreach k $fixed { lappend cells [dict get $row $k] }
    foreach k $param_names { lappend cells [expr {[dict exists [dict get $row params] $k] ? [dict get [dict get $row params] $k] : ""}] }
    foreach k $report_names { lappend cells [expr {[dict exists [dict get $row reports] $k] ? [dict get [dict get $row reports] $k] : ""}] }
    set failed_reasons {}
    dict for {r n} [dict get $row reasons] { if {$r ne "arrived"} { lappend failed_reasons "$r:$n" } }
    lappend cells [join $failed_reasons " "]
    set quoted {}
    foreach c $cells {
        lappend quoted [expr {[regexp {[,"\n]} $c] ? "\"[string map {\" \"\"} $c]\"" : $c}]
    }
    puts $csv [join $quoted ,]
}
close $csv

# JSON: the same, with each run's manifest.
set items {}
foreach row $rows {
    set fields {}
    foreach k $fixed {
        set v [dict get $row $k]
        lappend fields "[json_str $k]:[expr {$k in {run pose_source} ? [json_str $v] : [num_or_null $v]}]"
    }
    set p {}
    foreach {k v} [dict get $row params] { lappend p "[json_str $k]:[json_str $v]" }
    lappend fields "\"params\":\{[join $p ,]\}"
    set r {}
    foreach {k v} [dict get $row reports] {
        lappend r "[json_str $k]:[expr {[string is double -strict $v] ? $v : [json_str $v]}]"
    }
    lappend fields "\"reports\":\{[join $r ,]\}"
    set o {}
    dict for {k v} [dict get $row reasons] { lappend o "[json_str $k]:$v" }
    lappend fields "\"outcomes\":\{[join $o ,]\}"
    lappend fields "\"manifest\":[dict get $row manifest]"
    lappend items "\{[join $fields ,]\}"
}
set ok 0
foreach row $rows { if {[dict get $row exit] == 0} { incr ok } }
set per_hour null
if {$t0 ne "" && $t1 > $t0} { set per_hour [format %.1f [expr {3600.0 * [llength $rows] / ($t1 - $t0)}]] }
set json [open [file join $sweep summary.json] w]
puts $json "\{\"sweep\":[json_str $sweep],\"runs\":[llength $rows],\"succeeded\":$ok,\"runs_per_hour\":$per_hour,\"rows\":\[[join $items ,]\]\}"
close $json

# The plot: each chosen figure across the runs (one panel each, runs in order).
if {$plot_figures eq ""} { set plot_figures [join [expr {[llength $report_names] ? $report_names : {final_err_mean_in}}] ,] }
set figures [split $plot_figures ,]
set W 720; set H 220
set svg [open [file join $sweep plot.svg] w]
puts $svg "<svg xmlns='http://www.w3.org/2000/svg' width='$W' height='[expr {$H * [llength $figures]}]' font-family='sans-serif' font-size='12'>"
set panel 0
foreach fig $figures {
    set pts {}
    set i 0
    foreach row $rows {
        if {[dict exists $row $fig] && $fig ni {reports params reasons manifest}} {
            set v [dict get $row $fig]
        } elseif {[dict exists [dict get $row reports] $fig]} {
            set v [dict get [dict get $row reports] $fig]
        } elseif {[dict exists [dict get $row params] $fig]} {
            set v [dict get [dict get $row params] $fig]
        } else { set v "" }
        if {[string is double -strict $v]} { lappend pts $i $v [dict get $row run] }
        incr i
    }
    set y0 [expr {$panel * $H}]
    puts $svg "<text x='10' y='[expr {$y0 + 18}]'>$fig across [llength $rows] runs</text>"
    puts $svg "<rect x='60' y='[expr {$y0 + 30}]' width='[expr {$W - 80}]' height='[expr {$H - 70}]' fill='none' stroke='#888'/>"
    if {[llength $pts]} {
        set vs {}
        foreach {- v -} $pts { lappend vs $v }
        set lo [tcl::mathfunc::min {*}$vs]; set hi [tcl::mathfunc::max {*}$vs]
        if {$hi == $lo} { set hi [expr {$lo + 1.0}] }
        puts $svg "<text x='5' y='[expr {$y0 + 40}]'>[format %.4g $hi]</text><text x='5' y='[expr {$y0 + $H - 40}]'>[format %.4g $lo]</text>"
        set n [llength $rows]
        foreach {i v run} $pts {
            set x [expr {60 + ($W - 80) * ($n > 1 ? double($i) / ($n - 1) : 0.5)}]
            set y [expr {$y0 + $H - 40 - ($H - 70) * ($v - $lo) / ($hi - $lo)}]
            puts $svg "<circle cx='[format %.1f $x]' cy='[format %.1f $y]' r='3' fill='#1f77b4'><title>$run: $v</title></circle>"
        }
    } else {
        puts $svg "<text x='80' y='[expr {$y0 + $H / 2}]'>no numeric values</text>"
    }
    incr panel
}
puts $svg "</svg>"
close $svg

puts [format "%-24s %6s %5s %8s %8s %10s %10s %5s" run seed exit wall_s arrived final_err collisions rpt]
foreach row $rows {
    puts [format "%-24s %6s %5s %8.1f %4d/%-3d %10s %10d %5d" [dict get $row run] [dict get $row seed] \
        [dict get $row exit] [dict get $row wall_s] [dict get $row arrived] [dict get $row moves] \
        [dict get $row final_err_mean_in] [dict get $row collisions] [dict size [dict get $row reports]]]
}
puts "[llength $rows] runs, $ok exited 0[expr {$per_hour eq "null" ? "" : ", $per_hour runs per hour"}]; summary.csv, summary.json, plot.svg in $sweep"
