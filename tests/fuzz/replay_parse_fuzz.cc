// mint-replay's movement-file parsers (tcl/mint-replay.tcl: procs
// mint-replay-parse-setdest and mint-replay-parse-bonnmotion) in a Tcl 8.6
// interpreter that has sourced only those procs (the rest of the file needs
// ns's OTcl). A Tcl error is a fine answer when it says where: the file
// name and line ("scenario.movements:LINE"); one that does not, a crash or
// a hang is a finding. Input: [format][file bytes] (format: setdest,
// BonnMotion 2-D or 3-D).
#include <tcl.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

// Sources the parse procs of MINT_REPLAY_TCL: evaluates only its top-level
// "proc NAME" commands for the procs the parsers use.
const char* const kLoader = R"TCL(
set f [open $::mint_replay_tcl r]
set src [read $f]
close $f
set cmd ""
foreach line [split $src \n] {
    append cmd $line \n
    if {![info complete $cmd]} continue
    if {[regexp {^\s*proc\s+(mint-replay-number|mint-replay-parse-setdest|mint-replay-parse-bonnmotion)\s} $cmd]} {
        eval $cmd
    }
    set cmd ""
}
foreach p {mint-replay-number mint-replay-parse-setdest mint-replay-parse-bonnmotion} {
    if {[info procs $p] eq ""} { error "no proc $p in $::mint_replay_tcl" }
}
)TCL";

// The call on one input; returns "ok" or the error message.
const char* const kCall = R"TCL(
if {$::fuzz_format == 0} {
    set c [catch {mint-replay-parse-setdest /tmp/scenario.movements [split $::fuzz_text \n]} r]
} else {
    set c [catch {mint-replay-parse-bonnmotion /tmp/scenario.movements [split $::fuzz_text \n] $::fuzz_format} r]
}
if {$c == 0} { set r ok }
set r
)TCL";

Tcl_Interp* make_interp() {
  Tcl_Interp* interp = Tcl_CreateInterp();
  Tcl_SetVar(interp, "mint_replay_tcl", MINT_REPLAY_TCL, TCL_GLOBAL_ONLY);
  if (Tcl_Eval(interp, kLoader) != TCL_OK) {
    std::fprintf(stderr, "replay_parse_fuzz: loading %s: %s\n", MINT_REPLAY_TCL, Tcl_GetStringResult(interp));
    std::abort();
  }
  return interp;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Tcl_Interp* const interp = make_interp();  // once per process, as ns sources the file once
  static const Tcl_Encoding utf8 = Tcl_GetEncoding(interp, "utf-8");
  if (size == 0) return 0;
  const int format = data[0] % 3 == 0 ? 0 : 2 + data[0] % 3;  // setdest, or BonnMotion tuples of 3 or 4
  Tcl_DString text;
  Tcl_DStringInit(&text);
  Tcl_ExternalToUtfDString(utf8, reinterpret_cast<const char*>(data + 1),
                           static_cast<int>(size - 1), &text);
  Tcl_SetVar2Ex(interp, "fuzz_text", nullptr, Tcl_NewStringObj(Tcl_DStringValue(&text), Tcl_DStringLength(&text)),
                TCL_GLOBAL_ONLY);
  Tcl_DStringFree(&text);
  Tcl_SetVar2Ex(interp, "fuzz_format", nullptr, Tcl_NewIntObj(format), TCL_GLOBAL_ONLY);
  if (Tcl_Eval(interp, kCall) != TCL_OK) std::abort();  // the catch itself failed
  const std::string result = Tcl_GetStringResult(interp);
  if (result != "ok" && result.find("scenario.movements:") == std::string::npos) {
    std::fprintf(stderr, "replay_parse_fuzz: a parse error that does not say where: %s\n", result.c_str());
    std::abort();
  }
  return 0;
}
