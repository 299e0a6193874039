cmake_minimum_required(VERSION 3.20)
project(mint LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# For clang-tidy (scripts/tidy-changed.sh).
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MINT_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(MINT_SANITIZE)
  # float-cast-overflow: a double out of an integer's range cast to it (GCC's
  # -fsanitize=undefined leaves it out).
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# The fuzz build (tests/fuzz: build/fuzz, clang-14): every library it
# builds gets the fuzzer's coverage hooks and the sanitizers; the harnesses
# themselves link -fsanitize=fuzzer.
option(MINT_FUZZ "Build the libFuzzer harnesses (tests/fuzz; needs clang)" OFF)
if(MINT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d videoio aruco)
# What the tracker computes with. imgcodecs and videoio are not in it: they
# load ~230 more shared libraries, ~0.2 s of CPU per process start, so only
# the OpenCV I/O plug-in (tracker/opencv_io.hpp) and the tools that write
# pictures and videos link them.
set(MINT_OPENCV_COMPUTE opencv_core opencv_imgproc opencv_features2d opencv_calib3d opencv_aruco)
find_package(JPEG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(CPPUNIT REQUIRED IMPORTED_TARGET cppunit)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

enable_testing()

# One CppUnit test executable per unit; registered with ctest.
add_library(mint_cppunit_main STATIC tests/cppunit_main.cc)
target_link_libraries(mint_cppunit_main PUBLIC PkgConfig::CPPUNIT)
function(mint_add_cppunit_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE mint_cppunit_main ${T_LIBS})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endfunction()

# Developers can leave modules out of a build while they are in pieces.
set(MINT_SKIP_MODULES "" CACHE STRING "modules (directory names) to leave out of this build")

add_subdirectory(common)
foreach(module proto roomba tracker radio mobility-agent view ns2-mint tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST MINT_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()
