# ftasim: simulator of modular tetrahedral rotorcraft that assemble in flight.
cmake_minimum_required(VERSION 3.25)
project(ftasim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# Nothing reads errno after a maths call: without this, every std::sqrt carries an errno branch
# that keeps the per-rotor loops from vectorising. Results are unchanged (sqrt is exact either way).
add_compile_options(-fno-math-errno)

# Third-party packages, all from Debian bookworm (tools/deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
# Double-precision Bullet only: a plain find_package(Bullet) silently gives the float32 build.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# COIN-OR Clp for the fault analysis's linear programs (assembly/hover_feasibility.*).
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
# OMPL through its CMake config (its pkg-config file forces -std=c++14).
find_package(ompl REQUIRED)

include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(assembly)
add_subdirectory(engine)
add_subdirectory(planning)
add_subdirectory(tools)

enable_testing()
add_subdirectory(tests)
