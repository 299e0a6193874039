# tclsh manifest.tcl OUT_DIR REPO SCRIPT ARG...: writes OUT_DIR/manifest.json,
# what a result needs to be traced back and re-run: the project's commit,
# the ns-2 version, SHA-256 of the script, the testbed file, its calibration
# files and the movement files the run replayed, the seed, pose_source and
# the command line. Reads the run's mint.jsonl for the testbed it loaded.
lassign $argv out repo script
set args [lrange $argv 3 end]

proc sha256 {path} {
    if {![file readable $path]} { return null }
    return "\"[lindex [exec sha256sum $path] 0]\""
}
proc str {s} { return "\"[string map {\\ \\\\ \" \\\" \n \\n \t \\t} $s]\"" }
proc field {line key} {
    if {[regexp "\"$key\":(\"\[^\"\]*\"|-?\[0-9.eE+-\]+)" $line -> v]} { return $v }
    return null
}

set commit null
set dirty false
if {![catch {exec git -C $repo rev-parse HEAD} c]} {
    set commit [str $c]
    if {![catch {exec git -C $repo status --porcelain --untracked-files=no} st] && $st ne ""} { set dirty true }
}
set ns_version null
foreach dsc [glob -nocomplain [file join $repo build ns2-source *.dsc]] {
    set f [open $dsc]
    if {[regexp {\nVersion: (\S+)} [read $f] -> v]} { set ns_version [str "ns-2.35 (Debian source $v)"] }
    close $f
}

# The testbed header, the replays' file names.
set header ""
set replayed {}
set jsonl [file join $out mint.jsonl]
if {[file readable $jsonl]} {
    set f [open $jsonl]
    while {[gets $f line] >= 0} {
        if {$header eq "" && [string match {*"type":"testbed"*} $line]} { set header $line }
        if {[string match {*"type":"replay"*} $line]} { lappend replayed [string trim [field $line file] \"] }
    }
    close $f
}
set testbed [string trim [field $header file] \"]
set files [list [list script $script]]
if {$testbed ne "" && $testbed ne "null"} {
    lappend files [list testbed $testbed]
    # Calibration files named in the testbed file, relative to it.
    set f [open $testbed]
    foreach {all path} [regexp -all -inline {calibration:\s*([^,\s\}]+)} [read $f]] {
        set p [file join [file dirname $testbed] [string trim $path {"'}]]
        lappend files [list calibration $p]
    }
    close $f
}
foreach name $replayed {
    foreach dir [list [file dirname $script] [pwd]] {
        if {[file exists [file join $dir $name]]} { lappend files [list movements [file join $dir $name]]; break }
    }
}
set entries {}
foreach entry $files {
    lassign $entry role path
    lappend entries "    {\"role\": [str $role], \"path\": [str [file normalize $path]], \"sha256\": [sha256 $path]}"
}
set command [join [lmap a [concat [list ./mint run $script] $args] {str $a}] ", "]
set f [open [file join $out manifest.json] w]
puts $f "{
  \"commit\": $commit,
  \"dirty\": $dirty,
  \"ns_version\": $ns_version,
  \"command\": \[$command\],
  \"seed\": [field $header seed],
  \"pose_source\": [field $header pose_source],
  \"finished_utc\": [str [clock format [clock seconds] -gmt 1 -format %Y-%m-%dT%H:%M:%SZ]],
  \"files\": \[
[join $entries ",\n"]
  \]
}"
close $f
