#pragma once
// The stop button's path when the run does not answer: the safety stop
// without the agent, `mint-stop TESTBED` (the tool behind `./mint stop`),
// which sends STOP_NOW to every noded the testbed file names.
#include <string>

namespace mint::view {

// Runs mint-stop on the file (from $MINT_BIN_DIR, else beside this
// executable's build: ../bin), waits up to timeout_s, and says what happened.
std::string stop_nodeds(const std::string& testbed_file, double timeout_s = 5.0);

}  // namespace mint::view
