// Shared main for every CppUnit test executable: runs all registered suites,
// prints failures compiler-style, exits non-zero on any failure.
#include <cppunit/CompilerOutputter.h>
#include <cppunit/extensions/TestFactoryRegistry.h>
#include <cppunit/ui/text/TestRunner.h>

#include <iostream>

int main(int argc, char** argv) {
  CppUnit::TextUi::TestRunner runner;
  runner.addTest(CppUnit::TestFactoryRegistry::getRegistry().makeTest());
  runner.setOutputter(new CppUnit::CompilerOutputter(&runner.result(), std::cerr));
  // Optional argument: run only the named test or suite.
  const std::string only = argc > 1 ? argv[1] : "";
  return runner.run(only) ? 0 : 1;
}
