# A sweep run's manifest.json (scripts/sweep-run.sh):
#   sweep-manifest.tcl DIR REPO SCRIPT SEED EXIT T0 T1 [NAME=VALUE ...] -- [ARGS ...]
# What the run was: the commit (and whether the tree had changes), SHA-256
# of the script, the testbed file mint.jsonl names and the ns binary, the
# seed asked for and the one the testbed used, the parameters, the pose
# source (fidelity), the exit status and the wall time.
lassign $argv dir repo script seed rc t0 t1
set rest [lrange $argv 7 end]
set split [lsearch -exact $rest --]
set params [expr {$split < 0 ? $rest : [lrange $rest 0 [expr {$split - 1}]]}]
set args [expr {$split < 0 ? {} : [lrange $rest [expr {$split + 1}] end]}]

proc json_str {s} {
    return "\"[string map [list \\ \\\\ \" \\\" \n \\n \t \\t] $s]\""
}
proc sha256 {file} {
    if {![file isfile $file]} { return null }
    return [json_str [lindex [exec sha256sum $file] 0]]
}
set commit null; set dirty null
if {![catch {exec git -C $repo rev-parse HEAD} c]} {
    set commit [json_str $c]
    set dirty [expr {[catch {exec git -C $repo diff --quiet HEAD}] ? "true" : "false"}]
}
set testbed_file ""; set used_seed null; set pose_source ""
set log [file join $dir mint.jsonl]
if {[file exists $log]} {
    set f [open $log r]
    if {[gets $f line] >= 0 && [string match {*"type":"testbed"*} $line]} {
        regexp {"file":"([^"]*)"} $line -> testbed_file
        regexp {"seed":([0-9]+)} $line -> used_seed
        regexp {"pose_source":"([^"]*)"} $line -> pose_source
    }
    close $f
}
set p {}
foreach kv $params {
    regexp {^([^=]+)=(.*)$} $kv -> k v
    lappend p "[json_str $k]:[json_str $v]"
}
set a {}
foreach x $args { lappend a [json_str $x] }
set out [open [file join $dir manifest.json] w]
puts $out "\{\"run\":[json_str [file tail $dir]],\"commit\":$commit,\"tree_changed\":$dirty,\
\"script\":[json_str $script],\"script_sha256\":[sha256 $script],\
\"testbed_file\":[json_str $testbed_file],\"testbed_sha256\":[sha256 $testbed_file],\
\"ns_sha256\":[sha256 [file join $repo build bin ns]],\"seed\":$seed,\"testbed_seed\":$used_seed,\
\"params\":\{[join $p ,]\},\"args\":\[[join $a ,]\],\"pose_source\":[json_str $pose_source],\
\"exit\":$rc,\"wall_s\":[format %.3f [expr {$t1 - $t0}]],\"host\":[json_str [info hostname]]\}"
close $out
