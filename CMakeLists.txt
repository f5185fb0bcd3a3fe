cmake_minimum_required(VERSION 3.25)
project(crackle VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "2D polygon-beam DEM of crackling noise in three-point bending")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(CRACKLE_WERROR "Treat warnings as errors (CI)" OFF)
option(CRACKLE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(CRACKLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CRACKLE_BUILD_BENCH "Build Google Benchmark targets" ON)

include(cmake/CrackleWarnings.cmake)

# --- dependencies, all from Debian packages (.ci/install-deps.sh) ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Threads REQUIRED)
# Debian's VTK needs MPI found first, or configuration fails on MPI::MPI_C.
find_package(MPI REQUIRED COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel IOXML
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D
  InteractionStyle)
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)

add_subdirectory(src)

if(CRACKLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
