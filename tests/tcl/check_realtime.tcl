# examples/realtime.tcl: the diamond's checks, under the RealTime scheduler,
# with every pose's lag measured.
source [file join [file dirname [info script]] check_diamond.tcl]
source [file join [file dirname [info script]] checklib.tcl]
set lags [lmap p [of-type pose] { runlog-get $p lag_ms }]
expect {[llength $lags] > 100 && [lsearch $lags ""] < 0} "every pose carries its lag"
expect {[llength [of-type lag]] > 0} "lag summaries"
puts "check_realtime: ok, [llength $lags] poses with a lag"
